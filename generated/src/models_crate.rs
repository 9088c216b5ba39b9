// The body of every crate of generated kernels (`skyarm-generated`, `skyarm-study-models`):
// each crate's lib.rs `include!`s it after its own attributes.

pub use skyarm_model::Quantity;

pub use skyarm_model::registry::{
    BatchKernel, BatchKernels, DerivativeError, DerivativeKernels, FlatKernel, Layout, LengthMismatch, ModelInfo, SliceKernels,
};

/// Finds a compiled model by its spec's name.
pub fn find(name: &str) -> Option<&'static ModelInfo> {
    MODELS.iter().find(|m| m.name == name)
}

/// `out` (of `R * C` values, checked by the caller) as the `R x C` array a kernel's `_into`
/// writes: the kernel fills the caller's memory directly.
fn rows<T, const R: usize, const C: usize>(out: &mut [T]) -> Option<&mut [[T; C]; R]> {
    out.as_chunks_mut::<C>().0.try_into().ok()
}

/// `out` (of `Layout::len()` values, checked by the caller) as the `repr(C)` [`Quantities`]
/// whose memory is that flat layout.
fn quantities<T: skyarm_model::Real, const NQ: usize, const NU: usize>(out: &mut [T]) -> Option<&mut skyarm_model::Quantities<T, NQ, NU>> {
    // SAFETY: `Quantities` is `repr(C)` with only fields of `T` (arrays of `T`).
    unsafe { view_mut(out) }
}

/// Wraps one generated function as a [`FlatKernel`]: checks lengths, calls, writes out.
macro_rules! kernel {
    ($model:ident, $p:ident, $real:ty, $len:expr, |$q:ident, $qd:ident, $out:ident| $body:block) => {
        |q: &[$real], qd: &[$real], out: &mut [$real]| -> Result<(), LengthMismatch> {
            #[allow(unused_imports)]
            use $model::$p::*;
            use $model::{NQ, NU};
            let (Ok($q), Ok($qd)) = (<&[$real; NQ]>::try_from(q), <&[$real; NQ]>::try_from(qd)) else {
                return Err(LengthMismatch);
            };
            let _ = ($q, $qd, NU);
            if out.len() != $len {
                return Err(LengthMismatch);
            }
            let $out = out;
            $body
            Ok(())
        }
    };
}

macro_rules! kernels {
    ($model:ident, $p:ident, $real:ty) => {{
        #[allow(unused_imports)]
        use $model::{NQ, NU};
        SliceKernels::<$real> {
            mass_matrix: kernel!($model, $p, $real, NQ * NQ, |q, qd, out| {
                mass_matrix_into(q, rows::<$real, NQ, NQ>(out).ok_or(LengthMismatch)?);
            }),
            coriolis: kernel!($model, $p, $real, NQ, |q, qd, out| {
                coriolis_into(q, qd, <&mut [$real; NQ]>::try_from(out).map_err(|_| LengthMismatch)?);
            }),
            gravity: kernel!($model, $p, $real, NQ, |q, qd, out| {
                gravity_into(q, <&mut [$real; NQ]>::try_from(out).map_err(|_| LengthMismatch)?);
            }),
            nonlinear_effects: kernel!($model, $p, $real, NQ, |q, qd, out| {
                nonlinear_effects_into(q, qd, <&mut [$real; NQ]>::try_from(out).map_err(|_| LengthMismatch)?);
            }),
            jacobian: kernel!($model, $p, $real, 6 * NQ, |q, qd, out| {
                jacobian_into(q, rows::<$real, 6, NQ>(out).ok_or(LengthMismatch)?);
            }),
            jacobian_dot: kernel!($model, $p, $real, 6 * NQ, |q, qd, out| {
                jacobian_dot_into(q, qd, rows::<$real, 6, NQ>(out).ok_or(LengthMismatch)?);
            }),
            allocation: kernel!($model, $p, $real, 6 * NU, |q, qd, out| {
                allocation_into(&[q[3], q[4], q[5]], rows::<$real, 6, NU>(out).ok_or(LengthMismatch)?);
            }),
            end_effector: kernel!($model, $p, $real, 12, |q, qd, out| {
                let (position, rotation) = end_effector(q);
                out[..3].copy_from_slice(&position);
                out[3..].copy_from_slice(rotation.as_flattened());
            }),
            evaluate: kernel!($model, $p, $real, (Layout { nq: NQ, nu: NU }).len(), |q, qd, out| {
                evaluate_into(q, qd, quantities::<$real, NQ, NU>(out).ok_or(LengthMismatch)?);
            }),
        }
    }};
}

/// `s` as a `U` made only of `T`s (arrays of `T`, `Lanes` of `T`, `Quantities` of those),
/// `None` where the sizes differ.
///
/// # Safety
/// `U` must consist of `T`s alone, with `T`'s alignment and no padding (`Lanes` is
/// `repr(transparent)` over an array, `Quantities` `repr(C)` over arrays).
unsafe fn view_mut<T, U>(s: &mut [T]) -> Option<&mut U> {
    if core::mem::size_of_val(s) != core::mem::size_of::<U>() || core::mem::align_of::<U>() != core::mem::align_of::<T>() {
        return None;
    }
    // SAFETY: sizes and alignments checked; the caller vouches for the layout, and every bit
    // pattern of the floats is valid.
    Some(unsafe { &mut *(s.as_mut_ptr() as *mut U) })
}

/// Read-only [`view_mut`].
///
/// # Safety
/// As for [`view_mut`].
#[cfg(feature = "batched")]
unsafe fn view<T, U>(s: &[T]) -> Option<&U> {
    if core::mem::size_of_val(s) != core::mem::size_of::<U>() || core::mem::align_of::<U>() != core::mem::align_of::<T>() {
        return None;
    }
    // SAFETY: as in `view_mut`.
    Some(unsafe { &*(s.as_ptr() as *const U) })
}

/// One batched kernel on slices: views the inputs and the output as the width's arrays of
/// lanes (structure of arrays) and calls the entry point.
#[cfg(feature = "batched")]
macro_rules! batch_kernel {
    ($model:ident, $width:ident, $real:ty, |$simd:ident, $q:ident, $qd:ident, $out:ident : $ty:ty| $body:expr) => {
        |$simd: skyarm_model::Simd, q: &[$real], qd: &[$real], out: &mut [$real]| -> Result<(), LengthMismatch> {
            #[allow(unused_imports)]
            use $model::batched::$width::*;
            use $model::NQ;
            // SAFETY: the inputs and outputs are arrays (and `Quantities`) of `Lanes` of the
            // scalar.
            let ($q, $qd, $out) = unsafe { (view::<$real, [Lanes; NQ]>(q), view::<$real, [Lanes; NQ]>(qd), view_mut::<$real, $ty>(out)) };
            let (Some($q), Some($qd), Some($out)) = ($q, $qd, $out) else {
                return Err(LengthMismatch);
            };
            let _ = $qd;
            $body;
            Ok(())
        }
    };
}

#[cfg(feature = "batched")]
macro_rules! batch_kernels {
    ($model:ident, $width:ident, $real:ty) => {{
        #[allow(unused_imports)]
        use $model::{NQ, NU};
        BatchKernels::<$real> {
            lanes: $model::batched::$width::LANES,
            mass_matrix: batch_kernel!($model, $width, $real, |simd, q, qd, out: [[Lanes; NQ]; NQ]| mass_matrix_into(simd, q, out)),
            nonlinear_effects: batch_kernel!($model, $width, $real, |simd, q, qd, out: [Lanes; NQ]| nonlinear_effects_into(simd, q, qd, out)),
            jacobian: batch_kernel!($model, $width, $real, |simd, q, qd, out: [[Lanes; NQ]; 6]| jacobian_into(simd, q, out)),
            evaluate: batch_kernel!($model, $width, $real, |simd, q, qd, out: Quantities| evaluate_into(simd, q, qd, out)),
        }
    }};
}

/// Every width of a model's batched kernels.
#[cfg(feature = "batched")]
macro_rules! batched {
    ($model:ident, f64) => {
        &[batch_kernels!($model, f64x4, f64), batch_kernels!($model, f64x8, f64)]
    };
    ($model:ident, f32) => {
        &[batch_kernels!($model, f32x8, f32), batch_kernels!($model, f32x16, f32)]
    };
}

/// No batched kernels without the `batched` feature.
#[cfg(not(feature = "batched"))]
macro_rules! batched {
    ($model:ident, $p:ident) => {
        &[]
    };
}

macro_rules! registry {
    ($($model:ident),* $(,)?) => {
        /// Every model compiled into this crate.
        pub static MODELS: &[ModelInfo] = &[$(ModelInfo {
            name: $model::NAME,
            nq: $model::NQ,
            nu: $model::NU,
            spec_hash: $model::SPEC_HASH,
            spec: $model::SPEC,
            urdf: $model::URDF,
            f64: kernels!($model, f64, f64),
            f32: kernels!($model, f32, f32),
            batched_f64: batched!($model, f64),
            batched_f32: batched!($model, f32),
            derivatives_f64: $model::f64::DERIVATIVE_KERNELS,
            derivatives_f32: $model::f32::DERIVATIVE_KERNELS,
        }),*];

        /// Calls `visitor` with the compiled model `name`'s type, for code generic over
        /// [`skyarm_model::Robot`] (the controller) driven by a name chosen at run time.
        pub fn visit<V: skyarm_model::Visitor>(name: &str, visitor: V) -> Option<V::Output> {
            match name {
                $(n if n == $model::NAME => Some(visitor.visit::<$model::Model, { $model::NQ }, { $model::NU }>()),)*
                _ => None,
            }
        }
    };
}

include!(concat!(env!("OUT_DIR"), "/models.rs"));
