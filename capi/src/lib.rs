//! The C interface: for every compiled model `<m>`, `extern "C"` functions named after the
//! Rust kernels, `skyarm_<m>_mass_matrix(const double *q, double *out)` and the rest (f32
//! versions end in `_f32`), and the controller in caller-provided memory
//! (`skyarm_<m>_controller_size`, `_align`, `_init`, `_step`, each also `_f32`). Layouts are
//! those of docs/spec.md: matrices row-major, `evaluate` in `skyarm_model::registry::Layout`.
//! The navigation filter, for every model alike: `skyarm_navigation_*` (`navigation.rs`).
//! The header is `skyarm header` (cli/src/header.rs), from the same model list.
//!
//! No heap, and nothing unwinds across the boundary: a panic in an `extern "C"` function
//! aborts (Rust 2024), and the kernels and the law have no panicking path on valid pointers.
//! Null pointers are refused: kernels then write nothing, the controller returns
//! `SKYARM_BAD_ARGUMENT`. Types crossing the boundary are `#[repr(C)]` of fixed-width fields,
//! so one header serves the host and thumbv7em-none-eabihf.
//!
//! Depends on skyarm-model, skyarm-generated and skyarm-controller only (no_std on thumbv7em).

#![cfg_attr(target_os = "none", no_std)]

pub mod exports;
pub mod navigation;

use skyarm_controller::{ControlFault, Desired, Real, Report};

/// Status codes of the controller functions (`SKYARM_OK` and one per fault).
pub const SKYARM_OK: i32 = 0;
pub const SKYARM_NON_FINITE_MEASUREMENT: i32 = 1;
pub const SKYARM_JACOBIAN: i32 = 2;
pub const SKYARM_ALLOCATION: i32 = 3;
pub const SKYARM_EULER_SINGULARITY: i32 = 4;
/// A null or misaligned pointer.
pub const SKYARM_BAD_ARGUMENT: i32 = 5;

/// `ControlFault` as a status code.
pub fn status(fault: &ControlFault) -> i32 {
    match fault {
        ControlFault::NonFiniteMeasurement(..) => SKYARM_NON_FINITE_MEASUREMENT,
        ControlFault::Jacobian => SKYARM_JACOBIAN,
        ControlFault::Allocation => SKYARM_ALLOCATION,
        ControlFault::EulerSingularity { .. } => SKYARM_EULER_SINGULARITY,
    }
}

/// `skyarm_desired` (`T = double`) and `skyarm_desired_f32`: the desired end-effector state
/// in W, the rotation as rows.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CDesired<T> {
    pub position: [T; 3],
    pub velocity: [T; 3],
    pub acceleration: [T; 3],
    pub rotation: [T; 9],
    pub angular_velocity: [T; 3],
    pub angular_acceleration: [T; 3],
}

impl<T: Real> CDesired<T> {
    pub fn to_desired(&self) -> Desired<T> {
        let r = &self.rotation;
        Desired {
            position: self.position,
            velocity: self.velocity,
            acceleration: self.acceleration,
            rotation: [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
            angular_velocity: self.angular_velocity,
            angular_acceleration: self.angular_acceleration,
        }
    }
}

/// `skyarm_report` and `skyarm_report_f32`: what a step measured besides the command.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CReport<T> {
    /// Rotor inputs clamped with the wrench left inexact.
    pub clamped: u32,
    /// 1 when roll-pitch-yaw is near its singularity (|cos theta| < 0.1).
    pub near_singularity: u8,
    /// 1 when H1 or H3 was evaluated at or past its bound.
    pub barrier_saturated: u8,
    pub reserved: [u8; 2],
    pub position_error: T,
    pub orientation_error: T,
    pub sigma_min: T,
    pub damping: T,
    pub clearance: T,
}

impl<T: Copy> CReport<T> {
    pub fn of(r: &Report<T>) -> CReport<T> {
        CReport {
            clamped: r.clamped as u32,
            near_singularity: u8::from(r.near_singularity),
            barrier_saturated: u8::from(r.barrier_saturated),
            reserved: [0; 2],
            position_error: r.position_error,
            orientation_error: r.orientation_error,
            sigma_min: r.sigma_min,
            damping: r.damping,
            clearance: r.clearance,
        }
    }
}

// The header states these sizes (`static_assert`); both sides must agree.
const _: () = assert!(core::mem::size_of::<CDesired<f64>>() == 192 && core::mem::size_of::<CDesired<f32>>() == 96);
const _: () = assert!(core::mem::size_of::<CReport<f64>>() == 48 && core::mem::size_of::<CReport<f32>>() == 28);

/// Copies `N` values from a C pointer, or `None` for a null pointer.
///
/// # Safety
/// `p` is null or points to `N` readable values.
unsafe fn read<T: Copy, const N: usize>(p: *const T) -> Option<[T; N]> {
    if p.is_null() {
        return None;
    }
    // SAFETY: the caller passes N readable values (the header says how many).
    Some(unsafe { core::ptr::read_unaligned(p as *const [T; N]) })
}

/// Fills the kernel output `U` (plain `T`s without padding: an array of them, or the
/// `repr(C)` `Quantities`) at a C pointer: in place by the kernel's `_into` when `p` is
/// aligned for `U` (no copy through the stack), else bytewise from `value()`; nothing for a
/// null pointer.
///
/// # Safety
/// `p` is null or points to `size_of::<U>()` bytes the caller may write.
unsafe fn fill<T, U: Copy>(p: *mut T, into: impl FnOnce(&mut U), value: impl FnOnce() -> U) {
    if p.is_null() {
        return;
    }
    if (p as usize).is_multiple_of(core::mem::align_of::<U>()) {
        // SAFETY: non-null, aligned for `U`, and (caller) room for a `U` of plain floats.
        into(unsafe { &mut *(p as *mut U) });
    } else {
        let v = value();
        // SAFETY: as above; bytes have no alignment.
        unsafe { core::ptr::copy_nonoverlapping(&v as *const U as *const u8, p as *mut u8, core::mem::size_of::<U>()) };
    }
}

/// Writes `values` through a C pointer (nothing for a null pointer), byte by byte so that
/// a misaligned pointer is served too.
///
/// # Safety
/// `p` is null or points to `values.len()` writable values.
unsafe fn write<T: Copy>(p: *mut T, values: &[T]) {
    if !p.is_null() {
        // SAFETY: as the header documents, `p` has room for `values.len()` values; bytes have
        // no alignment.
        unsafe { core::ptr::copy_nonoverlapping(values.as_ptr() as *const u8, p as *mut u8, core::mem::size_of_val(values)) };
    }
}

#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Unreachable on valid pointers (see the module comment); a firmware may also link its own.
    loop {
        core::hint::spin_loop();
    }
}
