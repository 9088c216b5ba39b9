//! The no_std controller of a compiled model behind slices, for the simulator: the model is
//! chosen by name at run time, the control law is generic over it, and the registry
//! (`registry.rs`) joins the two. The precision is a choice too: the f32 law on the
//! f32 kernels is what a Cortex-M4F runs.

use skyarm_controller::{ControlFault, Controller, Desired, Kernels, Output, Real, Robot, Settings};

/// The precision the control law runs in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum Precision {
    #[default]
    F64,
    F32,
}

/// What one control step produced, in f64 whatever the law's precision.
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    /// Rotor inputs `u` (squared speeds), within the spec's bounds, after the rotor lead.
    pub rotors: Vec<f64>,
    /// Joint torques (forces for prismatic joints).
    pub joints: Vec<f64>,
    /// Rotor inputs the allocation clamped with the wrench left inexact.
    pub clamped: usize,
    /// Rotor-speed commands the rotor lead clamped to a bound.
    pub lead_clamped: usize,
    /// The joint acceleration was moved to one the rotors can give (`Report::bounded`).
    pub bounded: bool,
    /// The base's generalized forces the allocation could not give (`Report::unallocated`;
    /// NaN where the law allocates no wrench).
    pub unallocated: [f64; 6],
    pub position_error: f64,
    /// Angle of `R_e^T R_d`, rad.
    pub orientation_error: f64,
    /// Smallest singular value of J (estimated) and the damping used for `J^#`.
    pub sigma_min: f64,
    pub damping: f64,
    pub clearance: f64,
    pub barrier_saturated: bool,
    pub near_singularity: bool,
}

/// A control law the simulator can fly.
pub trait Flight: Send {
    fn settings(&self) -> &Settings;
    /// New settings from the next step on.
    fn set_settings(&mut self, settings: Settings);
    /// One control step at the measured `(q, qd)` (each of length nq).
    fn step(&mut self, q: &[f64], qd: &[f64], desired: &Desired) -> Result<Command, ControlFault>;
    /// The ESCs' report of the rotor speeds `age` control steps before the coming step (a
    /// law that does not use them ignores it).
    /// The land detector's verdict (`Controller::set_landed`); ignored by a law without it.
    fn set_landed(&mut self, _landed: bool) {}
    fn rotor_report(&mut self, _age: usize, _speeds: &[f64]) {}
    /// Each rotor's time constant as the law identified it, s (`None` unless it does).
    fn identified_time_constants(&self) -> Option<Vec<f64>> {
        None
    }
    /// The end-effector pose from the law's own kernels.
    fn end_effector(&self, q: &[f64]) -> ([f64; 3], [[f64; 3]; 3]);
    /// The observer's estimate of the unmodelled generalized acceleration.
    fn disturbance(&self) -> Vec<f64>;
    /// The base's centre of mass the law uses (estimated in flight when it is on), m in R.
    fn base_com(&self) -> [f64; 3];
    fn precision(&self) -> Precision;
    /// Calls `f` on every number the law carries between steps, in f64 (`Controller::visit_states`).
    fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64));
    /// A copy in the same state.
    fn clone_box(&self) -> Box<dyn Flight>;
}

struct Law<M, T, const NQ: usize, const NU: usize> {
    controller: Controller<M, T, NQ, NU>,
    out: Output<T, NQ, NU>,
    precision: Precision,
}

// By hand: a derive would ask `M: Clone` of the model's marker type.
impl<M, T: Real, const NQ: usize, const NU: usize> Clone for Law<M, T, NQ, NU> {
    fn clone(&self) -> Self {
        Law { controller: self.controller.clone(), out: self.out, precision: self.precision }
    }
}

fn narrow<T: Real, const N: usize>(x: &[f64]) -> [T; N] {
    core::array::from_fn(|k| T::from_f64(x[k]))
}

/// `f` on numbers of the law's precision, through f64 (a state visitor's).
pub(crate) fn widened<T: Real>(f: &mut dyn FnMut(&mut f64)) -> impl FnMut(&mut T) + '_ {
    move |x: &mut T| {
        let mut wide = x.to_f64();
        f(&mut wide);
        *x = T::from_f64(wide);
    }
}

fn widen<T: Real>(x: &[T]) -> Vec<f64> {
    x.iter().map(|v| v.to_f64()).collect()
}

impl<M, T, const NQ: usize, const NU: usize> Flight for Law<M, T, NQ, NU>
where
    M: Robot<NQ, NU> + Kernels<T, NQ, NU> + Send,
    T: Real + Send,
{
    fn settings(&self) -> &Settings {
        self.controller.settings()
    }
    fn set_settings(&mut self, settings: Settings) {
        self.controller.set_settings(settings);
    }
    fn step(&mut self, q: &[f64], qd: &[f64], desired: &Desired) -> Result<Command, ControlFault> {
        assert!(q.len() == NQ && qd.len() == NQ, "the simulator passes states of the model's size");
        self.controller.step(&narrow(q), &narrow(qd), &desired.cast(), &mut self.out)?;
        let (out, r) = (&self.out, &self.out.report);
        Ok(Command {
            rotors: widen(&out.rotors),
            joints: widen(out.joints()),
            clamped: r.clamped,
            lead_clamped: r.lead_clamped,
            bounded: r.bounded,
            unallocated: r.unallocated.map(T::to_f64),
            position_error: r.position_error.to_f64(),
            orientation_error: r.orientation_error.to_f64(),
            sigma_min: r.sigma_min.to_f64(),
            damping: r.damping.to_f64(),
            clearance: r.clearance.to_f64(),
            barrier_saturated: r.barrier_saturated,
            near_singularity: r.near_singularity,
        })
    }
    fn rotor_report(&mut self, age: usize, speeds: &[f64]) {
        assert!(speeds.len() == NU, "the simulator reports every rotor");
        self.controller.rotor_report(age, &narrow(speeds));
    }
    fn set_landed(&mut self, landed: bool) {
        self.controller.set_landed(landed);
    }
    fn identified_time_constants(&self) -> Option<Vec<f64>> {
        self.controller.identified_time_constants().map(|t| t.to_vec())
    }
    fn end_effector(&self, q: &[f64]) -> ([f64; 3], [[f64; 3]; 3]) {
        let (p, r) = self.controller.end_effector(&narrow(q));
        (p.map(T::to_f64), r.map(|row| row.map(T::to_f64)))
    }
    fn disturbance(&self) -> Vec<f64> {
        widen(self.controller.disturbance())
    }
    fn base_com(&self) -> [f64; 3] {
        self.controller.base_com().map(|x| x.to_f64())
    }
    fn precision(&self) -> Precision {
        self.precision
    }
    fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        self.controller.visit_states(&mut widened(f));
    }
    fn clone_box(&self) -> Box<dyn Flight> {
        Box::new(self.clone())
    }
}

/// The controller of model `M` in `precision` with its default settings.
pub fn make_controller<M: Robot<NQ, NU>, const NQ: usize, const NU: usize>(precision: Precision) -> Box<dyn Flight> {
    match precision {
        Precision::F64 => Box::new(Law { controller: Controller::<M, f64, NQ, NU>::default(), out: Output::default(), precision }),
        Precision::F32 => Box::new(Law { controller: Controller::<M, f32, NQ, NU>::default(), out: Output::default(), precision }),
    }
}

/// A controller's inputs at one step: the measured `(q, qd)` and the desired pose.
pub type Inputs = (Vec<f64>, Vec<f64>, Desired);

/// Wraps a controller and keeps every step's inputs (to replay a flight through another
/// controller: a firmware, the other precision, a counting allocator).
pub struct Recorder {
    pub inner: Box<dyn Flight>,
    pub inputs: Vec<Inputs>,
}

impl Flight for Recorder {
    fn settings(&self) -> &Settings {
        self.inner.settings()
    }
    fn set_settings(&mut self, settings: Settings) {
        self.inner.set_settings(settings);
    }
    fn step(&mut self, q: &[f64], qd: &[f64], desired: &Desired) -> Result<Command, ControlFault> {
        self.inputs.push((q.to_vec(), qd.to_vec(), *desired));
        self.inner.step(q, qd, desired)
    }
    // The reports and the land detector's verdicts are not recorded: a replay of `inputs`
    // through another controller flies without the identification and never landed (the
    // replays here, the firmware's, `no_heap.rs`' and `imu_suite.rs`', fly scenarios without
    // the ESCs' reports or a stand, or do not replay the law).
    fn rotor_report(&mut self, age: usize, speeds: &[f64]) {
        self.inner.rotor_report(age, speeds);
    }
    fn set_landed(&mut self, landed: bool) {
        self.inner.set_landed(landed);
    }
    fn identified_time_constants(&self) -> Option<Vec<f64>> {
        self.inner.identified_time_constants()
    }
    fn end_effector(&self, q: &[f64]) -> ([f64; 3], [[f64; 3]; 3]) {
        self.inner.end_effector(q)
    }
    fn disturbance(&self) -> Vec<f64> {
        self.inner.disturbance()
    }
    fn base_com(&self) -> [f64; 3] {
        self.inner.base_com()
    }
    fn precision(&self) -> Precision {
        self.inner.precision()
    }
    fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        self.inner.visit_states(f);
    }
    fn clone_box(&self) -> Box<dyn Flight> {
        Box::new(Recorder { inner: self.inner.clone_box(), inputs: self.inputs.clone() })
    }
}
