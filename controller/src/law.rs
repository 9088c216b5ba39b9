//! The end-effector controller of Sec. 3: exact feedback linearisation (inner loop, eq. 8),
//! task-space PD with the damped inverse and null-space projection (outer loop, eq. 11-14),
//! and the redundancy objectives of Sec. 3.2, on the compiled kernels of the nominal model:
//!
//! `u_e = a_d + K_1 (v_d - J qd) + K_2 e`                         (eq. 12-13)
//! `u_q = J^# (u_e - Jdot qd) + (I - J^# J) z`, `z = -grad H - K_N qd`   (eq. 11, 17)
//! `[u; tau_arm] = K^-1 (M u_q + c + d + g)`, `K = blockdiag(G_w, I)`     (eq. 8)
//!
//! Frames: positions, velocities and `omega` are in W. The orientation error of eq. (14),
//! `e_R = 1/2 [R_e^T R_d - R_d^T R_e]_v`, is in the end-effector frame; it is rotated into W
//! (`R_e e_R`) before it enters eq. (13), where everything else is in W.
//!
//! The controller owns fixed-size buffers sized by the model's constants: a step allocates
//! nothing and writes into the caller's [`Output`].

use core::marker::PhantomData;

use skyarm_model::{Kernels, Parameters, Quantities, Real, Robot};

use crate::allocation::MinimumNorm;
use crate::attitude_task::{AttitudeCoefficients, AttitudeTask, attitude_correction};
use crate::base_com::offset_wrench;
use crate::bounded_acceleration::{BoundedAcceleration, BoundedCoefficients, bound_acceleration};
use crate::com_estimation::{ComCoefficients, ComEstimation, update_com};
use crate::damped_inverse::{Damping, damped_inverse};
use crate::desaturation::{Desaturation, allocate};
pub use crate::desired::Desired;
use crate::equations::{generalized_forces, joint_acceleration, row_dot, task_acceleration};
use crate::estimator::{Estimator, EstimatorCoefficients, EstimatorState};
use crate::geometry::Mat3;
use crate::momentum_observer::{MomentumCoefficients, MomentumObserver, MomentumState};
use crate::observer::{Observer, ObserverCoefficients, ObserverState};
pub use crate::output::{ControlFault, Output, Report};
use crate::redundancy::posture_gradient;
use crate::redundancy::{Prepared, Redundancy};
use crate::rotor_identification::{IdentificationCoefficients, IdentificationState, RotorIdentification};
use crate::rotor_lead::{LeadCoefficients, RotorLead, RotorLeadState};

/// Gains of eq. (12)-(13): each pair defines `s^2 + K_1 s + K_2`, Hurwitz when positive.
/// The defaults are critically damped at 6 rad/s (position) and 9 rad/s (orientation): a
/// body whose true inertia is a fraction of the model's sees the loop gain grow by the
/// inverse of that fraction, and with the 4 ms delay and the 25 ms rotor lag these gains
/// leave room for it (docs/simulation.md).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Gains {
    /// `K_P2`
    pub position: f64,
    /// `K_P1`
    pub velocity: f64,
    /// `K_omega2`
    pub orientation: f64,
    /// `K_omega1`
    pub angular_velocity: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Gains { position: 36.0, velocity: 12.0, orientation: 81.0, angular_velocity: 18.0 }
    }
}

/// Every setting of the controller, in SI units (f64 whatever precision the law runs in).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub gains: Gains,
    pub redundancy: Redundancy,
    pub damping: Damping,
    /// `None`: the inner loop is the paper's eq. (8) alone.
    pub observer: Option<Observer>,
    /// `Some`: velocities (and the base's present position) from the state estimator on the
    /// measured positions, whose disturbance estimate replaces the observer's
    /// (`estimator.rs`); the measured velocities are then not used.
    pub estimator: Option<Estimator>,
    /// `None`: rotor speeds are commanded as allocated (the paper's controller ignores the
    /// rotors' lag).
    pub rotor_lead: Option<RotorLead>,
    /// `Some` (with the lead on): each rotor's time constant identified in flight from the
    /// ESCs' reports (`Controller::rotor_report`), the lead's zero per rotor at it
    /// (`rotor_identification.rs`).
    pub rotor_identification: Option<RotorIdentification>,
    /// How far the base's centre of mass is from where the model has it
    /// (`Parameters::base_com`), in R, m (a battery moved, a payload): the inner loop adds
    /// what that mass offset does to the base's generalized forces (`base_com.rs`).
    pub base_com: [f64; 3],
    /// `Some`: the centre of mass is estimated in flight from `base_com` on
    /// (`com_estimation.rs`).
    pub com_estimation: Option<ComEstimation>,
    /// `Some`: the base's roll and pitch held level as a second task under the end
    /// effector's (`attitude_task.rs`) instead of by H1's gradient alone.
    pub attitude: Option<AttitudeTask>,
    /// `Some`: the generalized-momentum observer's residual is the disturbance the inner
    /// loop takes out, in force space (`momentum_observer.rs`), instead of the observer's or
    /// the estimator's acceleration (the estimator, if on, still gives the velocities).
    pub momentum_observer: Option<MomentumObserver>,
    /// `Some`: a wrench the rotors cannot give is scaled by priority (`desaturation.rs`)
    /// instead of clamped rotor by rotor.
    pub desaturation: Option<Desaturation>,
    /// `Some`: where the rotors cannot give eq. (8)'s wrench, the joint acceleration moved to
    /// the nearest they can give, the attitude kept first (`bounded_acceleration.rs`).
    pub bounded_acceleration: Option<BoundedAcceleration>,
    /// Control period (s), for the observer's integration and the rotor lead.
    pub period: f64,
    /// `|cos theta|` below which commands are flagged `near_singularity` (0.1: 84 deg).
    pub singularity_warning: f64,
    /// `|cos theta|` below which no command is computed (1e-3: 89.94 deg).
    pub singularity_limit: f64,
}

impl Settings {
    /// The defaults for a model with these parameters.
    pub fn for_model<const NQ: usize, const NU: usize>(parameters: &Parameters<NQ, NU>) -> Settings {
        Settings {
            gains: Gains::default(),
            redundancy: Redundancy::for_model(parameters),
            damping: Damping::default(),
            // The disturbance in force space (momentum_observer.rs, 8 rad/s) instead of the
            // velocity observer's acceleration at the same bandwidth: a wrench the model
            // misses (rotors misplaced, a centre of mass off) is constant in force space but
            // moves with the configuration in acceleration space. On tuning seeds 1 and 2
            // (100 trials each) rotors misplaced at k = 10 lose 9 of 200 against 79, the
            // default errors at k = 10 and 15 1 and 3 against 1 and 1, random_1_5 (seed 1, 50
            // trials) at k = 5 and 10 0 and 11 against 7 and 24. Faster it loses base
            // inertias far lighter than the model's ("What limits experiment III").
            observer: None,
            estimator: None,
            rotor_lead: Some(RotorLead::default()),
            rotor_identification: None,
            base_com: [0.0; 3],
            com_estimation: None,
            attitude: None,
            momentum_observer: Some(MomentumObserver::default()),
            desaturation: None,
            // On tuning seeds 1 and 2 (100 trials each) the default errors at k = 15 lose 1
            // of 200 with it against 8, every realistic error at k = 5 10 against 33.
            bounded_acceleration: Some(BoundedAcceleration::default()),
            period: 0.002,
            singularity_warning: 0.1,
            singularity_limit: 1e-3,
        }
    }
}

/// The settings and the model's constants as the law uses them, computed once in its
/// precision when the settings are set: a Cortex-M4F emulates doubles, so no f64 arithmetic
/// runs per step.
#[derive(Clone, Copy, Debug)]
struct Coefficients<T, const NQ: usize> {
    /// `K_P2, K_P1, K_omega2, K_omega1`.
    gains: [T; 4],
    objectives: Prepared<T, NQ>,
    damping: (T, T),
    observer: Option<ObserverCoefficients<T>>,
    estimator: Option<EstimatorCoefficients<T>>,
    lead: Option<LeadCoefficients<T>>,
    identification: Option<IdentificationCoefficients<T>>,
    /// The model's viscous damping per coordinate.
    viscous: [T; NQ],
    /// Rotor input bounds and the speed bounds (their roots).
    inputs: (T, T),
    speeds: (T, T),
    singularity_warning: T,
    singularity_limit: T,
    /// The base's mass and gravity; whether the inner loop adds the base's centre of mass
    /// (off the origin or estimated) and the estimation's constants.
    base_mass: T,
    gravity: [T; 3],
    offset_com: bool,
    /// Where the model has the base's centre of mass (its kernels include it).
    model_com: [T; 3],
    /// `K_N`: the estimator's while it is on, else the redundancy's.
    null_damping: T,
    com_estimation: Option<ComCoefficients<T>>,
    attitude: Option<AttitudeCoefficients<T>>,
    momentum: Option<MomentumCoefficients<T>>,
    /// H4's `k4`.
    posture: Option<T>,
    desaturation: Option<Desaturation>,
    bounded: Option<BoundedCoefficients<T>>,
}

impl<T: Real, const NQ: usize> Coefficients<T, NQ> {
    fn new<const NU: usize>(s: &Settings, model: &Parameters<NQ, NU>) -> Self {
        let g = s.gains;
        let (u_min, u_max) = (T::from_f64(model.u_min), T::from_f64(model.u_max));
        Coefficients {
            gains: [g.position, g.velocity, g.orientation, g.angular_velocity].map(T::from_f64),
            objectives: s.redundancy.prepare(&model.limits),
            damping: s.damping.coefficients(),
            observer: s.observer.map(|o| ObserverCoefficients::new(&o, s.period)),
            estimator: s.estimator.map(|e| EstimatorCoefficients::new(&e, s.period)),
            lead: s.rotor_lead.map(|l| LeadCoefficients::new(&l, s.period)),
            identification: s
                .rotor_identification
                .zip(s.rotor_lead)
                .map(|(i, l)| IdentificationCoefficients::new(&i, l.time_constant, s.period)),
            viscous: model.damping.map(T::from_f64),
            inputs: (u_min, u_max),
            speeds: (u_min.max(T::ZERO).sqrt(), u_max.sqrt()),
            singularity_warning: T::from_f64(s.singularity_warning),
            singularity_limit: T::from_f64(s.singularity_limit),
            base_mass: T::from_f64(model.base_mass),
            gravity: model.gravity.map(T::from_f64),
            offset_com: s.base_com != [0.0; 3] || s.com_estimation.is_some(),
            model_com: model.base_com.map(T::from_f64),
            null_damping: T::from_f64(s.estimator.map_or(s.redundancy.null_damping, |e| e.null_damping)),
            com_estimation: s.com_estimation.map(|e| ComCoefficients::new(&e, s.period, model.base_mass)),
            attitude: s.attitude.as_ref().map(AttitudeCoefficients::new),
            momentum: s
                .momentum_observer
                .map(|m| MomentumCoefficients::new(&m, s.period, s.rotor_lead.map_or(m.actuator_lag, |l| l.target))),
            posture: s.redundancy.posture.map(|p| T::from_f64(p.gain)),
            desaturation: s.desaturation,
            bounded: s.bounded_acceleration.as_ref().map(BoundedCoefficients::new),
        }
    }
}

/// The controller of model `M` in precision `T` (`f32` or `f64`).
#[derive(Debug)]
pub struct Controller<M, T, const NQ: usize, const NU: usize> {
    settings: Settings,
    coefficients: Coefficients<T, NQ>,
    observer: ObserverState<T, NQ>,
    estimator: EstimatorState<T, NQ>,
    rotor_lead: RotorLeadState<T, NU>,
    identification: IdentificationState<T, NU>,
    momentum: MomentumState<T, NQ>,
    /// The damped inverse's inverse-iteration vector, carried between steps.
    inverse_guess: [T; 6],
    /// H4's `q^0`: the posture at the first step (`None` before it).
    rest: Option<[T; NQ]>,
    /// The base's centre of mass the inner loop uses (`Settings::base_com`, then estimated).
    com: [T; 3],
    /// The kernels' outputs of the step, written in place (no copy of them through the
    /// stack: a firmware's stack is small).
    kernels: Quantities<T, NQ, NU>,
    /// The flight stack's land detector: a stand or the ground holds the base.
    landed: bool,
    model: PhantomData<M>,
}

// By hand: a derive would ask `M: Clone` of the model's marker type.
impl<M, T: Real, const NQ: usize, const NU: usize> Clone for Controller<M, T, NQ, NU> {
    fn clone(&self) -> Self {
        Controller {
            settings: self.settings,
            coefficients: self.coefficients,
            observer: self.observer,
            estimator: self.estimator,
            rotor_lead: self.rotor_lead,
            identification: self.identification,
            momentum: self.momentum,
            inverse_guess: self.inverse_guess,
            rest: self.rest,
            com: self.com,
            kernels: self.kernels,
            landed: self.landed,
            model: PhantomData,
        }
    }
}

impl<M: Robot<NQ, NU> + Kernels<T, NQ, NU>, T: Real, const NQ: usize, const NU: usize> Default for Controller<M, T, NQ, NU> {
    fn default() -> Self {
        Self::new(Settings::for_model(&M::PARAMETERS))
    }
}

impl<M: Robot<NQ, NU> + Kernels<T, NQ, NU>, T: Real, const NQ: usize, const NU: usize> Controller<M, T, NQ, NU> {
    /// A controller with `settings` (see [`Settings::for_model`]), at rest.
    pub fn new(settings: Settings) -> Self {
        Controller {
            settings,
            coefficients: Coefficients::new(&settings, &M::PARAMETERS),
            observer: ObserverState::default(),
            estimator: EstimatorState::default(),
            rotor_lead: RotorLeadState::default(),
            identification: IdentificationState::default(),
            momentum: MomentumState::default(),
            inverse_guess: [T::ZERO; 6],
            rest: None,
            com: settings.base_com.map(T::from_f64),
            kernels: Quantities::zeros(),
            landed: false,
            model: PhantomData,
        }
    }

    /// Calls `f` on every number the law carries from one step to the next (the observer's,
    /// the estimator's, the rotor lead's, the centre of mass while it is estimated): what a
    /// linearisation of the closed loop perturbs (`skyarm margins`). The damped inverse's
    /// iteration vector is not among them: it only estimates `sigma_min`, which steers the
    /// damping only near a singularity. Nor is the rotor identification's: it estimates
    /// parameters over a 10 s memory, and a linearisation holds them where the flight so far
    /// left them (at a noise-free hover nothing excites them; their sums of products are
    /// second order in the loop's deviations and only decay). Only the parts that are on: a
    /// part that is off keeps numbers nothing reads.
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut T)) {
        let c = &self.coefficients;
        if c.estimator.is_some() {
            self.estimator.visit_states(f);
        } else if c.observer.is_some() {
            self.observer.visit_states(f);
        }
        if c.lead.is_some() {
            self.rotor_lead.visit_states(f);
        }
        if c.momentum.is_some() {
            self.momentum.visit_states(f);
        }
        if self.coefficients.com_estimation.is_some() {
            self.com.iter_mut().for_each(f);
        }
    }

    /// Forgets the filters' and observer's state (before a new flight).
    pub fn reset(&mut self) {
        *self = Self::new(self.settings);
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// New settings from the next step on (the filters' and observer's state are kept, and
    /// the centre-of-mass estimate unless `base_com` changed).
    pub fn set_settings(&mut self, settings: Settings) {
        if settings.base_com != self.settings.base_com {
            self.com = settings.base_com.map(T::from_f64);
        }
        self.settings = settings;
        self.coefficients = Coefficients::new(&settings, &M::PARAMETERS);
    }

    /// The base's centre of mass the inner loop uses, m in R (estimated when
    /// `Settings::com_estimation` is on).
    pub fn base_com(&self) -> [T; 3] {
        self.com
    }

    /// The current estimate of the unmodelled generalized acceleration (the estimator's
    /// when on, else the observer's).
    pub fn disturbance(&self) -> &[T; NQ] {
        if self.coefficients.estimator.is_some() { self.estimator.disturbance() } else { self.observer.disturbance() }
    }

    /// The land detector's verdict (PX4's `vehicle_land_detected`): while landed the
    /// disturbance estimates and the centre of mass hold still, since what they would learn
    /// is the support's force, not the plant's; the rotors' lags are still identified.
    pub fn set_landed(&mut self, landed: bool) {
        self.landed = landed;
    }

    /// The ESCs' report of the rotor speeds (rad/s) `age` control steps before the coming
    /// step, for the identification of their lags (ignored unless it is on).
    pub fn rotor_report(&mut self, age: usize, speeds: &[T; NU]) {
        if let Some(c) = &self.coefficients.identification {
            self.identification.report(c, age, speeds);
        }
    }

    /// Each rotor's time constant (s) as identified in flight (`None` unless that is on).
    pub fn identified_time_constants(&self) -> Option<[f64; NU]> {
        let c = self.coefficients.identification.as_ref()?;
        Some(self.identification.b(c).map(|b| crate::rotor_identification::time_constant(b, self.settings.period)))
    }

    /// The end-effector pose at `q` from the kernels (for initialising trajectories).
    pub fn end_effector(&self, q: &[T; NQ]) -> ([T; 3], Mat3<T>) {
        M::end_effector(q)
    }

    /// One control step at the measured state `(q, qd)`, into `out`. On a fault `out` is left
    /// as it was (the last command), so that a caller can hold it.
    pub fn step(&mut self, q: &[T; NQ], qd: &[T; NQ], desired: &Desired<T>, out: &mut Output<T, NQ, NU>) -> Result<(), ControlFault> {
        for (name, v) in [("q", q), ("qd", qd)] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(ControlFault::NonFiniteMeasurement(name, k));
            }
        }
        let c = &self.coefficients;
        let cos_pitch = q[4].cos().abs();
        if cos_pitch < c.singularity_limit {
            // `to_f64() as f32` folds to nothing when T is f32.
            return Err(ControlFault::EulerSingularity { pitch: q[4].to_f64() as f32, cos: cos_pitch.to_f64() as f32 });
        }
        let estimated: Option<([T; NQ], [T; NQ])> = c.estimator.as_ref().map(|e| {
            self.estimator.observe(e, q, !self.landed);
            let p = self.estimator.position();
            (core::array::from_fn(|i| if i < 6 { p[i] } else { q[i] }), *self.estimator.velocity())
        });
        let (q, qd) = match &estimated {
            Some((q, qd)) => (q, qd),
            None => (q, qd),
        };
        if let (Some(observer), None) = (&c.observer, &c.estimator) {
            self.observer.observe(observer, qd, !self.landed);
        }
        M::evaluate_into(q, qd, &mut self.kernels);
        let k = &self.kernels;
        if let Some(m) = &c.momentum {
            let known = match self.momentum.acceleration(m, qd) {
                Some(qdd) if c.offset_com => self.offset_wrench(q, qd, &qdd),
                _ => [T::ZERO; 6],
            };
            self.momentum.observe_kernels(m, k, &c.viscous, qd, &known, !self.landed);
        }
        let task = task_acceleration(k, qd, desired, c.gains);
        let inverse = damped_inverse(&k.jacobian, c.damping, &mut self.inverse_guess).ok_or(ControlFault::Jacobian)?;
        let mut gradient = [T::ZERO; NQ];
        let objectives = c.objectives.gradient(q, &mut gradient);
        if let Some(gain) = c.posture {
            let rest = *self.rest.get_or_insert(*q);
            posture_gradient(gain, &rest, q, &mut gradient);
        }
        let z: [T; NQ] = core::array::from_fn(|i| -gradient[i] - c.null_damping * qd[i]);
        let mut uq = joint_acceleration(k, qd, &task.task, &inverse, &z);
        if let Some(attitude) = &c.attitude {
            attitude_correction(attitude, &k.jacobian, &inverse, q, qd, &mut uq);
        }

        // Eq. (8): [u; tau_arm] = K^-1 (M u_q + c + d + g), K = blockdiag(G_w, I), with the
        // observer's estimate taken out of what is asked of the plant.
        let (mut compensated, mut tau) = self.forces(q, qd, &uq);
        // The allocation's minimum-norm inverse, factored once for the bound and the allocation.
        let minimum_norm = MinimumNorm::new(&k.allocation).ok_or(ControlFault::Allocation)?;
        let mut rotors = minimum_norm.inputs(core::array::from_fn(|r| tau[r]));
        let bounded = c.bounded.as_ref().is_some_and(|b| bound_acceleration(b, k, &minimum_norm, &rotors, c.inputs, &mut uq));
        if bounded {
            (compensated, tau) = self.forces(q, qd, &uq);
            rotors = minimum_norm.inputs(core::array::from_fn(|r| tau[r]));
        }
        if let Some(estimation) = c.com_estimation.as_ref().filter(|_| !self.landed) {
            // The base's moment the law's model still misses, in Euler-rate force space: the
            // momentum residual (already net of the offset estimated so far), or `M w` of an
            // acceleration observer's `w`.
            let euler_forces = match &c.momentum {
                Some(_) => [3, 4, 5].map(|r| self.momentum.residual()[r]),
                None => {
                    let w = if c.estimator.is_some() { self.estimator.disturbance() } else { self.observer.disturbance() };
                    [3, 4, 5].map(|r| row_dot(&k.mass_matrix[r], w))
                }
            };
            let specific_force = [0, 1, 2].map(|i| uq[i] - c.gravity[i]);
            update_com(estimation, &mut self.com, [q[3], q[4], q[5]], euler_forces, specific_force);
        }
        // Minimum-norm allocation (the inverse when nu = 6) within the rotor bounds.
        let (u_min, u_max) = c.inputs;
        let wrench = [tau[0], tau[1], tau[2], tau[3], tau[4], tau[5]];
        let clamped = allocate(k.allocation.as_flattened(), &wrench, c.desaturation.as_ref(), u_min, u_max, &mut rotors)
            .map_err(|_| ControlFault::Allocation)?;
        let given: [T; 6] = core::array::from_fn(|r| row_dot(&k.allocation[r], &rotors));
        let unallocated = core::array::from_fn(|r| wrench[r] - given[r]);
        // What the model expects the plant to do feeds an acceleration observer only: with
        // none running, the momentum observer records the delivered force and nothing
        // factors `M`.
        let expected = match &c.momentum {
            Some(m) if c.estimator.is_some() || c.observer.is_some() => self.momentum.allocated(m, k, &given, &tau, &compensated),
            Some(m) => {
                self.momentum.delivered(m, &given, &tau);
                compensated
            }
            None => compensated,
        };
        let mut lead_clamped = 0;
        if let Some(lead) = &c.lead {
            let speeds = rotors.map(|u| u.sqrt());
            let (commanded, count) = match &c.identification {
                Some(i) => {
                    let b = self.identification.b(i);
                    let led = self.rotor_lead.filter_identified(lead, &b, &speeds, c.speeds.0, c.speeds.1);
                    self.identification.record(&led.0);
                    led
                }
                None => self.rotor_lead.filter_counting(lead, &speeds, c.speeds.0, c.speeds.1),
            };
            rotors = commanded.map(|w| w * w);
            lead_clamped = count;
        }
        self.observer.applied(&expected);
        self.estimator.applied(&expected);
        *out = Output {
            rotors,
            tau,
            report: Report {
                clamped,
                lead_clamped,
                bounded,
                unallocated,
                position_error: task.position_error_squared.sqrt(),
                orientation_error: task.orientation_error,
                sigma_min: inverse.sigma_min,
                damping: inverse.lambda,
                clearance: objectives.clearance,
                barrier_saturated: objectives.barrier_saturated,
                near_singularity: cos_pitch < c.singularity_warning,
            },
        };
        Ok(())
    }

    /// Eq. (8) before the allocation at the joint acceleration `uq`: the acceleration asked
    /// of the plant with the disturbance estimate taken out, and the generalized forces.
    fn forces(&self, q: &[T; NQ], qd: &[T; NQ], uq: &[T; NQ]) -> ([T; NQ], [T; NQ]) {
        let (c, k) = (&self.coefficients, &self.kernels);
        let compensated: [T; NQ] = match (&c.momentum, &c.estimator, &c.observer) {
            (Some(_), _, _) => *uq,
            (None, Some(_), _) => core::array::from_fn(|i| uq[i] - self.estimator.disturbance()[i]),
            (None, None, Some(_)) => core::array::from_fn(|i| uq[i] - self.observer.disturbance()[i]),
            (None, None, None) => *uq,
        };
        let mut tau = generalized_forces(k, qd, &compensated, &c.viscous);
        if c.momentum.is_some() {
            tau.iter_mut().zip(self.momentum.residual()).for_each(|(t, r)| *t -= *r);
        }
        if c.offset_com {
            let offset = self.offset_wrench(q, qd, &compensated);
            tau.iter_mut().zip(offset).for_each(|(t, d)| *t += d);
        }
        (compensated, tau)
    }

    /// `base_com.rs`'s offset wrench of the estimate over the model's centre of mass.
    fn offset_wrench(&self, q: &[T; NQ], qd: &[T; NQ], qdd: &[T; NQ]) -> [T; 6] {
        let c = &self.coefficients;
        offset_wrench(c.base_mass, c.model_com, self.com, c.gravity, q, qd, qdd)
    }

    /// [`Controller::step`] on nalgebra vectors, returning the command.
    pub fn step_vectors(
        &mut self,
        q: &nalgebra::SVector<T, NQ>,
        qd: &nalgebra::SVector<T, NQ>,
        desired: &Desired<T>,
    ) -> Result<Output<T, NQ, NU>, ControlFault> {
        let mut out = Output::default();
        self.step(&(*q).into(), &(*qd).into(), desired, &mut out)?;
        Ok(out)
    }
}
