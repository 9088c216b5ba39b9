//! What a control step gives its caller: the command, what the step measured, and why it
//! could not compute one.

use skyarm_model::Real;

/// What one control step measured besides the command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report<T> {
    /// How many rotor inputs the allocation had to clamp this step with the wrench left
    /// inexact (a saturated wrench; inputs moved to a bound through the null space of a
    /// redundant rotor set do not count, nor does the lead's clamping on a fast change).
    pub clamped: usize,
    /// How many rotor-speed commands the rotor lead clamped to a bound this step (its lead on
    /// a fast change asks for more than the rotor has: a saturation too).
    pub lead_clamped: usize,
    /// The joint acceleration was moved to one the rotors can give this step
    /// (`bounded_acceleration.rs`): eq. (11)'s asked more than they have.
    pub bounded: bool,
    /// The base's generalized forces asked of the rotors less what the allocation gave
    /// within their bounds (zero unless saturated; desaturation puts it in the lateral force).
    pub unallocated: [T; 6],
    /// `|p_d - p_e|`, m, from the nominal kinematics.
    pub position_error: T,
    /// Angle of `R_e^T R_d`, rad.
    pub orientation_error: T,
    /// Estimated smallest singular value of J and the damping used for `J^#`.
    pub sigma_min: T,
    pub damping: T,
    /// Smallest clearance of the platform's cylinder to an obstacle (m; +inf without).
    pub clearance: T,
    pub barrier_saturated: bool,
    /// `|cos theta|` is below [`Settings::singularity_warning`]: roll-pitch-yaw is near its
    /// singularity (`det T = cos theta`, eq. 16), where `M` and `G_w` lose rank.
    pub near_singularity: bool,
}

/// What one control step produced, in the caller's memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output<T, const NQ: usize, const NU: usize> {
    /// Rotor inputs `u` (squared speeds), within the spec's bounds, after the rotor lead.
    pub rotors: [T; NU],
    /// Generalized forces `M u_q + c + d + g`: the base's six (which the rotors give through
    /// `G_w`), then the joint torques (forces for prismatic joints), `tau[6..]`.
    pub tau: [T; NQ],
    pub report: Report<T>,
}

impl<T: Real, const NQ: usize, const NU: usize> Default for Output<T, NQ, NU> {
    fn default() -> Self {
        let report = Report {
            clamped: 0,
            lead_clamped: 0,
            bounded: false,
            unallocated: [T::ZERO; 6],
            position_error: T::ZERO,
            orientation_error: T::ZERO,
            sigma_min: T::ZERO,
            damping: T::ZERO,
            clearance: T::INFINITY,
            barrier_saturated: false,
            near_singularity: false,
        };
        Output { rotors: [T::ZERO; NU], tau: [T::ZERO; NQ], report }
    }
}

impl<T, const NQ: usize, const NU: usize> Output<T, NQ, NU> {
    /// Joint torques (forces for prismatic joints).
    pub fn joints(&self) -> &[T] {
        &self.tau[6..]
    }
}

/// Why a step could not produce a command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlFault {
    /// A measurement is NaN or infinite: which (`"q"` or `"qd"`) and its index.
    NonFiniteMeasurement(&'static str, usize),
    /// The task Jacobian could not be inverted (non-finite kernel output).
    Jacobian,
    /// The allocation matrix is singular at this attitude.
    Allocation,
    /// The pitch is at the roll-pitch-yaw singularity (eq. 16). Single precision: an f32 law
    /// on a single-precision FPU widens nothing, not even on this path.
    EulerSingularity { pitch: f32, cos: f32 },
}

impl core::fmt::Display for ControlFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ControlFault::NonFiniteMeasurement(name, k) => write!(f, "non-finite measurement: {name}[{k}]"),
            ControlFault::Jacobian => write!(f, "the task Jacobian could not be inverted (non-finite kernel output)"),
            ControlFault::Allocation => write!(f, "the allocation matrix is singular at this attitude"),
            ControlFault::EulerSingularity { pitch, cos } => {
                write!(f, "pitch {pitch:.4} rad is at the roll-pitch-yaw singularity (cos theta = {cos:.1e}, eq. 16)")
            }
        }
    }
}

impl core::error::Error for ControlFault {}
