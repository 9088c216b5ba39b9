//! The generalized-momentum observer (De Luca and Mattone 2003; Tomic, Ott and Haddadin,
//! T-RO 2017) of the external and unmodelled generalized force, in the discrete form that
//! needs `M` at the step only. With `p = M qd`, the plant does
//! `p' = tau + C^T qd - g + tau_ext`, and the residual `r' = K_O (tau_ext - r)` follows the
//! force the model misses as a first-order lag. Over one period `T`,
//! `M (qd_k - qd_{k-1}) = T (tau_{k-1} - n + tau_ext)` to first order (`n = c + D qd + g`,
//! the `Mdot qd` of `p'` cancelling `C qd + C^T qd`), so
//!
//! `r_k = r_{k-1} + beta (M_k (qd_k - qd_{k-1}) / T + n_k - tau_{k-1} - r_{k-1})`,
//! `beta = 1 - exp(-K_O T)`,
//!
//! and the inner loop asks for `tau = M u_q + n - r`. `tau_{k-1}` is what the actuators
//! delivered, not what was asked: the base's wrench the allocation could give within the
//! rotor bounds (saturation is not a disturbance: the residual does not wind up on it),
//! lagged as the rotors lag (the rotor lead's target time constant), the joints' torques as
//! asked.
//!
//! Against the extended-state observers (`observer.rs` on the velocities, `estimator.rs`
//! on the positions), which estimate the missing generalized *acceleration* with a second
//! or third-order error dynamics, the residual converges in first order on a force: a
//! centre of mass off the frame is a constant moment in force space but an acceleration
//! that moves with the configuration and the commanded motion (`M_plant^-1 M_model`).
//! At the same bandwidth a step disturbance is 92 % estimated after `2.5 / K_O` where the
//! third-order observer is at 46 %: the platform tilts for less time before it is held.

use skyarm_model::{Quantities, Real};

use skyarm_model::cholesky;

/// The momentum observer's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MomentumObserver {
    /// `K_O` of the base's six rows, rad/s.
    pub bandwidth: f64,
    /// `K_O` of the joints' rows, rad/s (`None`: the base's).
    pub joint_bandwidth: Option<f64>,
    /// A second first-order stage on the residual, rad/s (`None`: the residual as it is).
    pub smoothing: Option<f64>,
    /// The time constant by which the base's delivered wrench follows the allocated one, s,
    /// without the rotor lead (with it, the lead's target is that time constant; 0: at once).
    pub actuator_lag: f64,
}

impl Default for MomentumObserver {
    fn default() -> Self {
        MomentumObserver { bandwidth: 8.0, joint_bandwidth: None, smoothing: None, actuator_lag: 0.008 }
    }
}

/// `beta` and the lag's weight per period, in the law's precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentumCoefficients<T> {
    /// The base's rows' and the joints'.
    beta: T,
    joint_beta: T,
    smoothing: Option<T>,
    lag: T,
    inverse_period: T,
}

impl<T: Real> MomentumCoefficients<T> {
    /// `lag`: the delivered wrench's time constant (the rotor lead's target, or
    /// `settings.actuator_lag` without the lead).
    pub fn new(settings: &MomentumObserver, period: f64, lag: f64) -> Self {
        MomentumCoefficients {
            beta: T::from_f64(1.0 - (-settings.bandwidth * period).exp()),
            joint_beta: T::from_f64(1.0 - (-settings.joint_bandwidth.unwrap_or(settings.bandwidth) * period).exp()),
            smoothing: settings.smoothing.map(|b| T::from_f64(1.0 - (-b * period).exp())),
            lag: T::from_f64(1.0 - (-period / lag.max(1e-9)).exp()),
            inverse_period: T::from_f64(1.0 / period),
        }
    }
}

/// The observer's memory between steps.
#[derive(Clone, Copy, Debug)]
pub struct MomentumState<T, const NQ: usize> {
    /// The first-order residual.
    first_order: [T; NQ],
    /// What the law takes out: the residual through the second stage (the first-order
    /// residual itself without one).
    residual: [T; NQ],
    /// The generalized force delivered during the last period (base rows lagged).
    delivered: [T; NQ],
    /// The velocities of the last step (`None` before the first).
    last_velocity: Option<[T; NQ]>,
    /// Whether `delivered` holds a step's force (the first starts there, unlagged).
    primed: bool,
}

impl<T: Real, const NQ: usize> Default for MomentumState<T, NQ> {
    fn default() -> Self {
        MomentumState { first_order: [T::ZERO; NQ], residual: [T::ZERO; NQ], delivered: [T::ZERO; NQ], last_velocity: None, primed: false }
    }
}

impl<T: Real, const NQ: usize> MomentumState<T, NQ> {
    /// `r`, the generalized force the model misses, N or N m.
    pub fn residual(&self) -> &[T; NQ] {
        &self.residual
    }

    /// Calls `f` on every number carried between steps (nothing before the first step).
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut T)) {
        if let Some(v) = self.last_velocity.as_mut() {
            self.first_order.iter_mut().chain(self.residual.iter_mut()).chain(self.delivered.iter_mut()).chain(v.iter_mut()).for_each(f);
        }
    }

    /// `(qd - qd_prev) / T`, the acceleration the residual's update sees (None at the first
    /// step): a force the law adds to `n` as a function of the acceleration is evaluated there.
    pub fn acceleration(&self, c: &MomentumCoefficients<T>, qd: &[T; NQ]) -> Option<[T; NQ]> {
        self.last_velocity.map(|last| core::array::from_fn(|i| (qd[i] - last[i]) * c.inverse_period))
    }

    /// The residual's update at the step's `M`, `n` and velocities (`learn`: whether it
    /// integrates; not while the vehicle is landed, when a stand takes what it misses).
    pub fn observe(&mut self, c: &MomentumCoefficients<T>, mass_matrix: &[[T; NQ]; NQ], n: &[T; NQ], qd: &[T; NQ], learn: bool) {
        if let Some(dv) = self.acceleration(c, qd).filter(|_| learn) {
            for i in 0..NQ {
                let mut momentum_rate = T::ZERO;
                for j in 0..NQ {
                    momentum_rate += mass_matrix[i][j] * dv[j];
                }
                let missing = momentum_rate + n[i] - self.delivered[i];
                let beta = if i < 6 { c.beta } else { c.joint_beta };
                self.first_order[i] += beta * (missing - self.first_order[i]);
                self.residual[i] = match c.smoothing {
                    Some(b) => self.residual[i] + b * (self.first_order[i] - self.residual[i]),
                    None => self.first_order[i],
                };
            }
        }
        self.last_velocity = Some(*qd);
    }

    /// [`observe`](Self::observe) at the step's kernels: `n = c + D qd + g`, `viscous` the
    /// diagonal of `D`.
    /// `known` is a force the law models beyond the kernels (`base_com.rs`'s offset wrench at
    /// the observed acceleration), added to `n`: the residual is then what the law's whole
    /// model misses, and the law does not take the offset out twice.
    pub fn observe_kernels<const NU: usize>(
        &mut self,
        c: &MomentumCoefficients<T>,
        k: &Quantities<T, NQ, NU>,
        viscous: &[T; NQ],
        qd: &[T; NQ],
        known: &[T; 6],
        learn: bool,
    ) {
        let n: [T; NQ] =
            core::array::from_fn(|i| k.coriolis[i] + viscous[i] * qd[i] + k.gravity[i] + if i < 6 { known[i] } else { T::ZERO });
        self.observe(c, &k.mass_matrix, &n, qd, learn);
    }

    /// After the allocation: records as delivered the wrench `given` that its inputs give
    /// within their bounds (`G u`, before the rotor lead, which only undoes the rotors' lag: what saturation took
    /// away is not a disturbance to estimate) and the joints' `tau`; returns what the model
    /// then expects the plant to do, `compensated - M^-1 r` (told that, an estimator's
    /// velocities stay unbiased whatever `r` is, and its own disturbance does not fight `r`).
    pub fn allocated<const NU: usize>(
        &mut self,
        c: &MomentumCoefficients<T>,
        k: &Quantities<T, NQ, NU>,
        given: &[T; 6],
        tau: &[T; NQ],
        compensated: &[T; NQ],
    ) -> [T; NQ] {
        self.delivered(c, given, tau);
        match cholesky::factor(&k.mass_matrix) {
            Some(l) => {
                let a = cholesky::solve(&l, self.residual);
                core::array::from_fn(|i| compensated[i] - a[i])
            }
            None => *compensated,
        }
    }

    /// Records the generalized force delivered from this step on: `base` the wrench the
    /// allocation gave (the first six rows, lagged; the first step's unlagged: a hover
    /// starts at its wrench), `tau`'s rows for the joints.
    pub fn delivered(&mut self, c: &MomentumCoefficients<T>, base: &[T; 6], tau: &[T; NQ]) {
        let lag = if self.primed { c.lag } else { T::ONE };
        self.primed = true;
        for i in 0..NQ {
            if i < 6 {
                self.delivered[i] += lag * (base[i] - self.delivered[i]);
            } else {
                self.delivered[i] = tau[i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Not learning (landed), the residual holds whatever the momentum does; learning, the
    /// same steps move it.
    #[test]
    fn the_residual_holds_still_while_it_does_not_learn() {
        let c = MomentumCoefficients::<f64>::new(&MomentumObserver::default(), 0.002, 0.008);
        let m = [[2.0, 0.1], [0.1, 1.0]];
        let steps = |state: &mut MomentumState<f64, 2>, learn: bool| {
            for k in 0..10 {
                state.observe(&c, &m, &[1.0, 0.5], &[0.01 * k as f64, 0.0], learn);
            }
            *state.residual()
        };
        assert_eq!(steps(&mut MomentumState::default(), false), [0.0; 2]);
        assert!(steps(&mut MomentumState::default(), true).iter().all(|r| r.abs() > 0.1));
    }

    /// A plant `M qdd = tau - n + tau_ext` with a constant SPD `M`, constant `n`, delivered
    /// force `tau` exactly as recorded (no lag), integrated exactly over each period: the
    /// residual must follow `tau_ext` as `1 - (1 - beta)^k`, to round-off of the products.
    #[test]
    fn the_residual_follows_a_constant_external_force_in_first_order() {
        const NQ: usize = 3;
        let m = [[2.0, 0.3, 0.1], [0.3, 1.0, 0.2], [0.1, 0.2, 0.5]];
        let n = [1.0, -2.0, 0.5];
        let tau = [3.0, 0.0, -1.0];
        let ext = [0.4, -0.7, 0.2];
        let settings = MomentumObserver { bandwidth: 30.0, joint_bandwidth: None, smoothing: None, actuator_lag: 0.0 };
        let period = 0.002;
        let c = MomentumCoefficients::<f64>::new(&settings, period, settings.actuator_lag);
        // qdd = M^-1 (tau - n + ext), by solving once with the adjugate of M.
        let rhs: [f64; 3] = core::array::from_fn(|i| tau[i] - n[i] + ext[i]);
        let qdd = solve3(&m, &rhs);
        let mut state = MomentumState::<f64, NQ>::default();
        let mut qd = [0.1, 0.0, -0.2];
        state.observe(&c, &m, &n, &qd, true);
        let base = [tau[0], tau[1], tau[2], 0.0, 0.0, 0.0];
        state.delivered(&c, &base, &tau);
        let beta = 1.0 - (-30.0f64 * period).exp();
        for k in 1..=200 {
            qd = core::array::from_fn(|i| qd[i] + period * qdd[i]);
            state.observe(&c, &m, &n, &qd, true);
            state.delivered(&c, &base, &tau);
            let expected = 1.0 - (1.0 - beta).powi(k);
            for i in 0..NQ {
                let want = ext[i] * expected;
                assert!((state.residual()[i] - want).abs() < 1e-11, "step {k}, {i}: {} against {want}", state.residual()[i]);
            }
        }
    }

    /// With a joint bandwidth of its own, the base's six rows follow a constant force at
    /// `K_O` and the joints' at theirs: on a plant `M qdd = tau - n + tau_ext` with a
    /// diagonal `M` (each row on its own), to round-off of the products.
    #[test]
    fn the_joints_rows_follow_at_their_own_bandwidth() {
        const NQ: usize = 8;
        let m: [[f64; NQ]; NQ] = core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 0.5 + 0.25 * i as f64 } else { 0.0 }));
        let ext: [f64; NQ] = core::array::from_fn(|i| 0.3 - 0.1 * i as f64);
        let settings = MomentumObserver { bandwidth: 40.0, joint_bandwidth: Some(8.0), smoothing: None, actuator_lag: 0.0 };
        let period = 0.002;
        let c = MomentumCoefficients::<f64>::new(&settings, period, 0.0);
        let (n, tau) = ([0.0; NQ], [0.0; NQ]);
        let mut state = MomentumState::<f64, NQ>::default();
        let mut qd = [0.0; NQ];
        state.observe(&c, &m, &n, &qd, true);
        state.delivered(&c, &[0.0; 6], &tau);
        let beta = |bandwidth: f64| 1.0 - (-bandwidth * period).exp();
        for k in 1..=100 {
            qd = core::array::from_fn(|i| qd[i] + period * ext[i] / m[i][i]);
            state.observe(&c, &m, &n, &qd, true);
            state.delivered(&c, &[0.0; 6], &tau);
            for i in 0..NQ {
                let b = beta(if i < 6 { 40.0 } else { 8.0 });
                let want = ext[i] * (1.0 - (1.0 - b).powi(k));
                assert!((state.residual()[i] - want).abs() < 1e-12, "step {k}, {i}: {} against {want}", state.residual()[i]);
            }
        }
    }

    /// The second stage lags the residual without changing where it settles: on the plant of
    /// the test above, a residual smoothed at 30 rad/s stays between zero and the first-order
    /// one at every step and reaches the constant force to 1e-9 within 6 s (48 time constants).
    #[test]
    fn the_smoothed_residual_lags_the_first_order_one_and_settles_on_the_force() {
        const NQ: usize = 6;
        let m: [[f64; NQ]; NQ] = core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 + 0.1 * i as f64 } else { 0.0 }));
        let ext: [f64; NQ] = core::array::from_fn(|i| 0.5 - 0.2 * i as f64);
        let period = 0.002;
        let run = |smoothing: Option<f64>, steps: usize| {
            let settings = MomentumObserver { bandwidth: 8.0, joint_bandwidth: None, smoothing, actuator_lag: 0.0 };
            let c = MomentumCoefficients::<f64>::new(&settings, period, 0.0);
            let mut state = MomentumState::<f64, NQ>::default();
            let mut qd = [0.0; NQ];
            state.observe(&c, &m, &[0.0; NQ], &qd, true);
            state.delivered(&c, &[0.0; 6], &[0.0; NQ]);
            (0..steps)
                .map(|_| {
                    qd = core::array::from_fn(|i| qd[i] + period * ext[i] / m[i][i]);
                    state.observe(&c, &m, &[0.0; NQ], &qd, true);
                    state.delivered(&c, &[0.0; 6], &[0.0; NQ]);
                    *state.residual()
                })
                .collect::<std::vec::Vec<_>>()
        };
        let (first, smoothed) = (run(None, 3000), run(Some(30.0), 3000));
        for (k, (f, s)) in first.iter().zip(&smoothed).enumerate() {
            for i in 0..NQ {
                assert!(s[i].abs() <= f[i].abs() && s[i] * ext[i] >= 0.0, "step {k}, {i}: {} against {}", s[i], f[i]);
            }
        }
        let last = smoothed.last().unwrap();
        assert!((0..NQ).all(|i| (last[i] - ext[i]).abs() < 1e-9 * ext[i].abs().max(1.0)), "{last:?}");
    }

    /// With the momentum observer on, an acceleration observer beside it changes nothing of
    /// the command: the law factors `M` for what the model expects only when one runs, and
    /// the commands of 300 steps along a drifting state are the same bits either way.
    #[test]
    fn the_command_does_not_depend_on_an_unused_acceleration_observer() {
        use crate::{Controller, Desired, Output, Settings};
        use skyarm_generated::tilthex_arm4::{Model, NQ, NU};
        use skyarm_model::Robot;
        let plain = Settings::for_model(&Model::PARAMETERS);
        assert!(plain.momentum_observer.is_some() && plain.observer.is_none(), "the defaults");
        let beside = Settings { observer: Some(crate::observer::Observer::default()), ..plain };
        let (mut a, mut b) = (Controller::<Model, f64, NQ, NU>::new(plain), Controller::<Model, f64, NQ, NU>::new(beside));
        let (mut out_a, mut out_b) = (Output::default(), Output::default());
        let mut q = [0.0; NQ];
        q[2] = 1.5;
        q[7] = 0.3;
        let desired = Desired::at_rest([0.3, 0.0, 1.2], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        for step in 0..300 {
            let t = step as f64 * 0.002;
            let qd: [f64; NQ] = core::array::from_fn(|i| 0.2 * libm::sin(3.0 * t + i as f64));
            q.iter_mut().zip(&qd).for_each(|(x, v)| *x += 0.002 * v);
            a.step(&q, &qd, &desired, &mut out_a).unwrap();
            b.step(&q, &qd, &desired, &mut out_b).unwrap();
            assert_eq!(out_a.rotors.map(f64::to_bits), out_b.rotors.map(f64::to_bits), "step {step}");
            assert_eq!(out_a.tau.map(f64::to_bits), out_b.tau.map(f64::to_bits), "step {step}");
        }
    }

    fn solve3(m: &[[f64; 3]; 3], b: &[f64; 3]) -> [f64; 3] {
        let det = |a: &[[f64; 3]; 3]| {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        };
        let d = det(m);
        core::array::from_fn(|col| {
            let mut a = *m;
            for r in 0..3 {
                a[r][col] = b[r];
            }
            det(&a) / d
        })
    }
}
