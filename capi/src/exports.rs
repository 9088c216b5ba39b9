//! The exported functions of every compiled model, from one macro over
//! `skyarm_generated::for_each_model!`: each kernel of the kernel table
//! (`skyarm_model::for_each_kernel!`) and the controller, for f64 and f32.

/// A C kernel's output: written in place where the pointer is aligned for the output's
/// type (or copied whole), the pose (a tuple, whose layout Rust does not fix) entry by entry.
macro_rules! c_write {
    ($real:ty, $out:ident, $into:ident, $name:ident, ($($arg:ident),*); pose) => {{
        let (p, r) = <M as Kernels<$real, NQ, NU>>::$name($(&$arg),*);
        unsafe { crate::write($out, &p) };
        if !$out.is_null() {
            unsafe { crate::write($out.add(3), r.as_flattened()) };
        }
    }};
    ($real:ty, $out:ident, $into:ident, $name:ident, ($($arg:ident),*); $($output:tt)*) => {
        unsafe {
            crate::fill(
                $out,
                |o| <M as Kernels<$real, NQ, NU>>::$into($(&$arg,)* o),
                || <M as Kernels<$real, NQ, NU>>::$name($(&$arg),*),
            )
        }
    };
}

/// The C functions of the kernel table's rows: `skyarm_<model>_<kernel><suffix>(inputs...,
/// out)`, each input of its row's length, `out` row-major (the C header says the sizes).
macro_rules! c_kernels {
    (($m:ident, $real:ty, $suffix:literal) $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {$(
        #[doc = $doc]
        #[unsafe(export_name = concat!("skyarm_", stringify!($m), "_", stringify!($name), $suffix))]
        pub unsafe extern "C" fn $name($($arg: *const $real,)* out: *mut $real) {
            $(let Some($arg) = (unsafe { crate::read::<$real, $len>($arg) }) else { return };)*
            c_write!($real, out, $into, $name, ($($arg),*); $($output)*);
        }
    )*};
}

/// The kernels of one model in one precision: `$real` and the suffix of the C names.
macro_rules! kernels {
    ($m:ident, $p:ident, $real:ty, $suffix:literal) => {
        use skyarm_generated::$m::{NQ, NU};
        use skyarm_model::Kernels;
        #[cfg(not(all(feature = "fused", target_arch = "x86_64")))]
        type M = skyarm_generated::$m::Model;
        #[cfg(all(feature = "fused", target_arch = "x86_64"))]
        type M = skyarm_generated::$m::fused::Model;
        // `evaluate` fills the caller's buffer as a `Quantities`: its size must be the layout's
        // (no padding), so that its bytes are the flat layout.
        const _: () = assert!(
            core::mem::size_of::<skyarm_model::Quantities<$real, NQ, NU>>()
                == skyarm_model::registry::Layout { nq: NQ, nu: NU }.len() * core::mem::size_of::<$real>()
        );

        skyarm_model::for_each_kernel!(c_kernels($m, $real, $suffix));

        type Law = skyarm_controller::Controller<M, $real, NQ, NU>;

        /// Bytes of memory a controller needs.
        #[unsafe(export_name = concat!("skyarm_", stringify!($m), "_controller_size", $suffix))]
        pub extern "C" fn controller_size() -> u32 {
            core::mem::size_of::<Law>() as u32
        }
        /// Its alignment, bytes.
        #[unsafe(export_name = concat!("skyarm_", stringify!($m), "_controller_align", $suffix))]
        pub extern "C" fn controller_align() -> u32 {
            core::mem::align_of::<Law>() as u32
        }
        /// A controller with the default settings, at rest, in `memory` (size and alignment
        /// as above).
        #[unsafe(export_name = concat!("skyarm_", stringify!($m), "_controller_init", $suffix))]
        pub unsafe extern "C" fn controller_init(memory: *mut core::ffi::c_void) -> i32 {
            let memory = memory as *mut Law;
            if memory.is_null() || !memory.is_aligned() {
                return crate::SKYARM_BAD_ARGUMENT;
            }
            // SAFETY: non-null, aligned, and the caller provides controller_size() bytes.
            unsafe { memory.write(Law::default()) };
            crate::SKYARM_OK
        }
        /// The land detector's verdict (`Controller::set_landed`): nonzero while a stand or
        /// the ground holds the base, so that the disturbance estimates hold still.
        #[unsafe(export_name = concat!("skyarm_", stringify!($m), "_controller_set_landed", $suffix))]
        pub unsafe extern "C" fn controller_set_landed(controller: *mut core::ffi::c_void, landed: i32) -> i32 {
            let controller = controller as *mut Law;
            if controller.is_null() || !controller.is_aligned() {
                return crate::SKYARM_BAD_ARGUMENT;
            }
            // SAFETY: checked non-null and aligned; initialised by controller_init.
            unsafe { (*controller).set_landed(landed != 0) };
            crate::SKYARM_OK
        }
        /// One control step: rotor inputs (NU, squared speeds) and generalized forces (NQ,
        /// joint torques from index 6) into the caller's arrays, the report into `report`
        /// (may be null). On a fault the outputs are left as they were.
        #[unsafe(export_name = concat!("skyarm_", stringify!($m), "_controller_step", $suffix))]
        pub unsafe extern "C" fn controller_step(
            controller: *mut core::ffi::c_void,
            q: *const $real,
            qd: *const $real,
            desired: *const crate::CDesired<$real>,
            rotors: *mut $real,
            tau: *mut $real,
            report: *mut crate::CReport<$real>,
        ) -> i32 {
            let controller = controller as *mut Law;
            if controller.is_null() || !controller.is_aligned() || desired.is_null() || rotors.is_null() || tau.is_null() {
                return crate::SKYARM_BAD_ARGUMENT;
            }
            let (Some(q), Some(qd)) = (unsafe { crate::read::<$real, NQ>(q) }, unsafe { crate::read::<$real, NQ>(qd) }) else {
                return crate::SKYARM_BAD_ARGUMENT;
            };
            // SAFETY: checked non-null and aligned; initialised by controller_init.
            let (controller, desired) = unsafe { (&mut *controller, core::ptr::read_unaligned(desired)) };
            let mut out = skyarm_controller::Output::default();
            match controller.step(&q, &qd, &desired.to_desired(), &mut out) {
                Ok(()) => {
                    unsafe {
                        crate::write(rotors, &out.rotors);
                        crate::write(tau, &out.tau);
                        if !report.is_null() {
                            core::ptr::write_unaligned(report, crate::CReport::of(&out.report));
                        }
                    }
                    crate::SKYARM_OK
                }
                Err(fault) => crate::status(&fault),
            }
        }
    };
}

macro_rules! models {
    ($($m:ident),* $(,)?) => {
        $(
            #[allow(clippy::missing_safety_doc)]
            pub mod $m {
                /// Double precision.
                pub mod f64 {
                    kernels!($m, f64, f64, "");
                }
                /// Single precision (the `_f32` functions).
                pub mod f32 {
                    kernels!($m, f32, f32, "_f32");
                }
            }
        )*
    };
}

skyarm_generated::for_each_model!(models);
