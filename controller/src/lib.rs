//! The controller of Ryll et al. 2018, Sec. 3, on a compiled model: exact feedback
//! linearisation of the whole aerial manipulator (eq. 8), end-effector tracking with the
//! redundancy resolved in the task's null space (eq. 11-14, 17-20), and additions the paper
//! does not have, each switchable in [`Settings`]: on by default the generalized-momentum
//! observer (the force the model misses, taken out in force space), the rotor-lag lead and
//! the joint acceleration bounded by the rotors; on where a flight stack's sensing asks for
//! them the state estimator, the navigation filter, desaturation by priority, the rotors'
//! lags and the base's centre of mass identified in flight (docs/simulation.md lists them).
//!
//! `#![no_std]` and allocation-free: a [`Controller`] is generic over the model (any
//! `M: skyarm_model::Robot<NQ, NU>`, such as a generated module's `Model`) and the precision
//! (`f32` for a Cortex-M4F, `f64` on a desktop); it owns fixed-size buffers and
//! [`Controller::step`] writes into the caller's [`Output`].
//!
//! ```ignore
//! use skyarm_controller::{Controller, Desired, Output};
//! let mut controller = Controller::<tilthex_arm4::Model, f32, 10, 6>::default();
//! let mut out = Output::default();
//! controller.step(&q, &qd, &Desired::at_rest(p, r), &mut out)?;
//! ```
//!
//! Depends on skyarm-model, libm and nalgebra only (no_std, no heap; `.ci/run` checks that no
//! desktop crate reaches it).

#![no_std]
// `!(x > 0.0)` is how the checks refuse NaN along with the non-positive numbers.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops read like the sums they implement (`sum_k a_ik b_kj`).
#![allow(clippy::needless_range_loop)]

// The tests print and collect (the crate itself never does).
#[cfg(test)]
extern crate std;

pub mod allocation;
pub mod attitude_task;
pub mod base_com;
pub mod bounded_acceleration;
pub mod com_estimation;
pub mod damped_inverse;
pub mod desaturation;
mod desired;
mod equations;
pub mod estimator;
pub mod geometry;
mod law;
pub mod momentum_observer;
pub mod navigation;
pub mod observer;
mod output;
pub mod redundancy;
pub mod rotor_identification;
pub mod rotor_lead;
pub mod tilt_envelope;

pub use attitude_task::AttitudeTask;
pub use bounded_acceleration::BoundedAcceleration;
pub use com_estimation::ComEstimation;
pub use damped_inverse::Damping;
pub use desaturation::Desaturation;
pub use estimator::Estimator;
pub use law::{ControlFault, Controller, Desired, Gains, Output, Report, Settings};
pub use momentum_observer::MomentumObserver;
pub use navigation::{Navigation, NavigationSettings};
pub use observer::Observer;
pub use redundancy::{JointLimits, LevelPlatform, Obstacle, ObstacleAvoidance, Obstacles, Redundancy};
pub use rotor_lead::RotorLead;
pub use skyarm_model::{Kernels, Parameters, Real, Robot};
