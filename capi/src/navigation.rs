//! The navigation filter (`skyarm_controller::navigation`) from C, one for all models (it
//! knows the base, not the arm): `skyarm_navigation_size`, `_align`, `_init` in caller
//! memory, `_imu` per IMU sample, `_fix` per motion-capture fix (stamped when taken; a late
//! one is applied at its stamp), `_base_state` for the law's `q[0..6]`, `qd[0..6]`; each
//! also `_f32`. It keeps `HISTORY` states: fixes up to 15 samples late (15 ms at 1 kHz).

use skyarm_controller::navigation::{Fix, FixOutcome, Imu, Navigation, NavigationSettings};

/// States the C filter keeps.
pub const HISTORY: usize = 16;

/// Status of `_fix` beyond `SKYARM_OK` (applied): refused by the innovation gate, older than
/// every kept state (`SKYARM_NON_FINITE_MEASUREMENT` for a NaN).
pub const SKYARM_FIX_GATED: i32 = 6;
pub const SKYARM_FIX_TOO_OLD: i32 = 7;

/// `skyarm_navigation_settings`: [`NavigationSettings`] with the rotation as rows, in
/// double whatever the filter's precision (converted once, at `_init`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CNavigationSettings {
    pub imu_rotation: [f64; 9],
    pub imu_position: [f64; 3],
    pub gyro_noise_density: f64,
    pub accel_noise_density: f64,
    pub gyro_bias_walk: f64,
    pub accel_bias_walk: f64,
    pub gyro_bias_sigma: f64,
    pub accel_bias_sigma: f64,
    pub velocity_sigma: f64,
    pub position_noise: f64,
    pub attitude_noise: f64,
    pub gate: f64,
    pub gravity: f64,
}

const _: () = assert!(core::mem::size_of::<CNavigationSettings>() == 184);

impl CNavigationSettings {
    pub fn of(s: &NavigationSettings) -> CNavigationSettings {
        CNavigationSettings {
            imu_rotation: *s.imu_rotation.as_flattened().first_chunk().expect("nine"),
            imu_position: s.imu_position,
            gyro_noise_density: s.gyro_noise_density,
            accel_noise_density: s.accel_noise_density,
            gyro_bias_walk: s.gyro_bias_walk,
            accel_bias_walk: s.accel_bias_walk,
            gyro_bias_sigma: s.gyro_bias_sigma,
            accel_bias_sigma: s.accel_bias_sigma,
            velocity_sigma: s.velocity_sigma,
            position_noise: s.position_noise,
            attitude_noise: s.attitude_noise,
            gate: s.gate,
            gravity: s.gravity,
        }
    }

    pub fn settings(&self) -> NavigationSettings {
        let r = &self.imu_rotation;
        NavigationSettings {
            imu_rotation: [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
            imu_position: self.imu_position,
            gyro_noise_density: self.gyro_noise_density,
            accel_noise_density: self.accel_noise_density,
            gyro_bias_walk: self.gyro_bias_walk,
            accel_bias_walk: self.accel_bias_walk,
            gyro_bias_sigma: self.gyro_bias_sigma,
            accel_bias_sigma: self.accel_bias_sigma,
            velocity_sigma: self.velocity_sigma,
            position_noise: self.position_noise,
            attitude_noise: self.attitude_noise,
            gate: self.gate,
            gravity: self.gravity,
        }
    }
}

/// The defaults (`NavigationSettings::default()`) into `out`.
///
/// # Safety
/// `out` is null or points to a writable `skyarm_navigation_settings`.
#[unsafe(export_name = "skyarm_navigation_default_settings")]
pub unsafe extern "C" fn default_settings(out: *mut CNavigationSettings) -> i32 {
    if out.is_null() {
        return crate::SKYARM_BAD_ARGUMENT;
    }
    // SAFETY: non-null, writable (caller); unaligned write.
    unsafe { core::ptr::write_unaligned(out, CNavigationSettings::of(&NavigationSettings::default())) };
    crate::SKYARM_OK
}

macro_rules! navigation {
    ($real:ty, $suffix:literal) => {
        type Filter = Navigation<$real, { super::HISTORY }>;

        /// `memory` as the filter `_init` put there, or `None` (null, misaligned).
        unsafe fn filter<'a>(memory: *mut core::ffi::c_void) -> Option<&'a mut Filter> {
            let p = memory as *mut Filter;
            // SAFETY: non-null and aligned; initialised by `_init` (the caller's contract).
            (!p.is_null() && p.is_aligned()).then(|| unsafe { &mut *p })
        }

        /// Bytes of memory a filter needs.
        #[unsafe(export_name = concat!("skyarm_navigation_size", $suffix))]
        pub extern "C" fn size() -> u32 {
            core::mem::size_of::<Filter>() as u32
        }
        /// Its alignment, bytes.
        #[unsafe(export_name = concat!("skyarm_navigation_align", $suffix))]
        pub extern "C" fn align() -> u32 {
            core::mem::align_of::<Filter>() as u32
        }
        /// A filter in `memory` with `settings` (null: the defaults); it starts at its first fix.
        #[unsafe(export_name = concat!("skyarm_navigation_init", $suffix))]
        pub unsafe extern "C" fn init(memory: *mut core::ffi::c_void, settings: *const super::CNavigationSettings) -> i32 {
            let p = memory as *mut Filter;
            if p.is_null() || !p.is_aligned() {
                return crate::SKYARM_BAD_ARGUMENT;
            }
            let settings = if settings.is_null() {
                NavigationSettings::default()
            } else {
                // SAFETY: non-null, readable (caller).
                unsafe { core::ptr::read_unaligned(settings) }.settings()
            };
            // SAFETY: non-null, aligned, `size()` bytes (caller).
            unsafe { p.write(Filter::new(settings)) };
            crate::SKYARM_OK
        }
        /// One IMU sample in the IMU's axes: `gyro[3]` (rad/s), `accel[3]` (specific force,
        /// m/s^2), taken at `stamp_us` (microseconds).
        #[unsafe(export_name = concat!("skyarm_navigation_imu", $suffix))]
        pub unsafe extern "C" fn imu(memory: *mut core::ffi::c_void, stamp_us: u64, gyro: *const $real, accel: *const $real) -> i32 {
            let (Some(filter), Some(gyro), Some(accel)) =
                (unsafe { filter(memory) }, unsafe { crate::read::<$real, 3>(gyro) }, unsafe { crate::read::<$real, 3>(accel) })
            else {
                return crate::SKYARM_BAD_ARGUMENT;
            };
            filter.propagate(&Imu { stamp_us, gyro, accel });
            crate::SKYARM_OK
        }
        /// A motion-capture fix of the base frame taken at `stamp_us`: `position[3]` (m, W)
        /// and `quaternion[4]` (w, x, y, z; base to W). `SKYARM_OK` when applied.
        #[unsafe(export_name = concat!("skyarm_navigation_fix", $suffix))]
        pub unsafe extern "C" fn fix(
            memory: *mut core::ffi::c_void,
            stamp_us: u64,
            position: *const $real,
            quaternion: *const $real,
        ) -> i32 {
            let (Some(filter), Some(position), Some(attitude)) =
                (unsafe { filter(memory) }, unsafe { crate::read::<$real, 3>(position) }, unsafe { crate::read::<$real, 4>(quaternion) })
            else {
                return crate::SKYARM_BAD_ARGUMENT;
            };
            match filter.fix(&Fix { stamp_us, position, attitude }) {
                FixOutcome::Accepted(_) => crate::SKYARM_OK,
                FixOutcome::Gated(_) => super::SKYARM_FIX_GATED,
                FixOutcome::TooOld => super::SKYARM_FIX_TOO_OLD,
                FixOutcome::NotFinite => crate::SKYARM_NON_FINITE_MEASUREMENT,
            }
        }
        /// The base as the law reads it: `q[6]` (origin in W, roll-pitch-yaw) and `qd[6]`.
        #[unsafe(export_name = concat!("skyarm_navigation_base_state", $suffix))]
        pub unsafe extern "C" fn base_state(memory: *mut core::ffi::c_void, q: *mut $real, qd: *mut $real) -> i32 {
            let Some(filter) = (unsafe { filter(memory) }) else { return crate::SKYARM_BAD_ARGUMENT };
            if q.is_null() || qd.is_null() {
                return crate::SKYARM_BAD_ARGUMENT;
            }
            let (base, rates) = filter.base_state();
            unsafe {
                crate::write(q, &base);
                crate::write(qd, &rates);
            }
            crate::SKYARM_OK
        }
    };
}

/// Double precision.
#[allow(clippy::missing_safety_doc)]
pub mod f64 {
    use super::*;
    navigation!(f64, "");
}

/// Single precision (the `_f32` functions).
#[allow(clippy::missing_safety_doc)]
pub mod f32 {
    use super::*;
    navigation!(f32, "_f32");
}

/// The exported names (the header's and its test's list).
pub const FUNCTIONS: [&str; 6] =
    ["navigation_size", "navigation_align", "navigation_init", "navigation_imu", "navigation_fix", "navigation_base_state"];
