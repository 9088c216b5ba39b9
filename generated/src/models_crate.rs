// The body of every crate of generated kernels (`skyarm-generated`, `skyarm-study-models`):
// each crate's lib.rs `include!`s it after its own attributes.

pub use skyarm_model::Quantity;

pub use skyarm_model::registry::{FlatKernel, Layout, LengthMismatch, ModelInfo, SliceKernels};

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
    if core::mem::size_of_val(out) != core::mem::size_of::<skyarm_model::Quantities<T, NQ, NU>>() {
        return None;
    }
    // SAFETY: `Quantities` is `repr(C)` with only fields of `T` (arrays of `T`), so it has
    // `T`'s alignment and no padding; `out` is that many `T`s, aligned for `T`, borrowed
    // mutably for the lifetime of the result, and every bit pattern of the floats is valid.
    Some(unsafe { &mut *(out.as_mut_ptr() as *mut skyarm_model::Quantities<T, NQ, NU>) })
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

macro_rules! registry {
    ($($model:ident),* $(,)?) => {
        /// Every model compiled into this crate.
        pub static MODELS: &[ModelInfo] = &[$(ModelInfo {
            name: $model::NAME,
            nq: $model::NQ,
            nu: $model::NU,
            spec_hash: $model::SPEC_HASH,
            spec: $model::SPEC,
            f64: kernels!($model, f64, f64),
            f32: kernels!($model, f32, f32),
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
