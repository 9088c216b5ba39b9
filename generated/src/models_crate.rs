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

/// A slice kernel's argument: `q` and `qd` as they are, `eta` from `q[3..6]`.
macro_rules! slice_argument {
    (q; $q:ident, $qd:ident) => {
        $q
    };
    (qd; $q:ident, $qd:ident) => {
        $qd
    };
    (eta; $q:ident, $qd:ident) => {
        &[$q[3], $q[4], $q[5]]
    };
}

/// Calls a kernel's `_into` on `out` seen as its output type, or writes the pose (a tuple,
/// whose layout Rust does not fix) entry by entry.
macro_rules! slice_write {
    ($real:ty, $out:ident, $into:ident, $name:ident, ($($arg:ident),*); matrix $r:tt $c:tt) => {
        $into($($arg,)* rows::<$real, $r, $c>($out).ok_or(LengthMismatch)?)
    };
    ($real:ty, $out:ident, $into:ident, $name:ident, ($($arg:ident),*); vector $n:tt) => {
        $into($($arg,)* <&mut [$real; $n]>::try_from($out).map_err(|_| LengthMismatch)?)
    };
    ($real:ty, $out:ident, $into:ident, $name:ident, ($($arg:ident),*); pose) => {{
        let (position, rotation) = $name($($arg),*);
        $out[..3].copy_from_slice(&position);
        $out[3..].copy_from_slice(rotation.as_flattened());
    }};
    ($real:ty, $out:ident, $into:ident, $name:ident, ($($arg:ident),*); quantities) => {
        $into($($arg,)* quantities::<$real, NQ, NU>($out).ok_or(LengthMismatch)?)
    };
}

/// One precision's [`SliceKernels`] of a model: each row of the kernel table wrapped as a
/// [`FlatKernel`] that checks lengths, calls the kernel and writes into `out`.
macro_rules! slice_kernels {
    (($model:ident, $p:ident, $real:ty) $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        SliceKernels::<$real> {$(
            $name: |q: &[$real], qd: &[$real], out: &mut [$real]| -> Result<(), LengthMismatch> {
                use $model::$p::*;
                use $model::{NQ, NU};
                let (Ok(q), Ok(qd)) = (<&[$real; NQ]>::try_from(q), <&[$real; NQ]>::try_from(qd)) else {
                    return Err(LengthMismatch);
                };
                let _ = (q, qd);
                if out.len() != skyarm_model::kernel_output_data!($($output)*).entries(NQ, NU) {
                    return Err(LengthMismatch);
                }
                $(let $arg = slice_argument!($arg; q, qd);)*
                slice_write!($real, out, $into, $name, ($($arg),*); $($output)*);
                Ok(())
            },
        )*}
    };
}

macro_rules! kernels {
    ($model:ident, $p:ident, $real:ty) => {
        skyarm_model::for_each_kernel!(slice_kernels($model, $p, $real))
    };
}

/// A model's fused kernels (module `fused`) on slices, where the crate has them.
#[cfg(all(feature = "fused", target_arch = "x86_64"))]
macro_rules! fused {
    ($model:ident, $p:ident, $real:ty) => {
        Some({
            use $model::fused;
            kernels!(fused, $p, $real)
        })
    };
}

/// No fused kernels without the `fused` feature, or off x86-64.
#[cfg(not(all(feature = "fused", target_arch = "x86_64")))]
macro_rules! fused {
    ($model:ident, $p:ident, $real:ty) => {
        None
    };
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

/// A batched kernel's output in lanes (the width's module's `Quantities` for `evaluate`).
#[cfg(feature = "batched")]
macro_rules! lanes_output {
    (matrix $r:tt $c:tt) => { [[Lanes; $c]; $r] };
    (vector $n:tt) => { [Lanes; $n] };
    (quantities) => { Quantities };
}

/// One width's [`BatchKernels`] of a model, from the kernel table's batched rows.
#[cfg(feature = "batched")]
macro_rules! batch_kernels {
    (($model:ident, $width:ident, $real:ty) $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {{
        #[allow(unused_imports)]
        use $model::{NQ, NU};
        BatchKernels::<$real> {
            lanes: $model::batched::$width::LANES,
            $($name: batch_kernel!($model, $width, $real, |simd, q, qd, out: lanes_output!($($output)*)| $into(simd, $(slice_argument!($arg; q, qd),)* out)),)*
        }
    }};
}

/// Every width of a model's batched kernels.
#[cfg(feature = "batched")]
macro_rules! batched {
    ($model:ident, f64) => {
        &[
            skyarm_model::for_each_kernel!(@batched batch_kernels($model, f64x4, f64)),
            skyarm_model::for_each_kernel!(@batched batch_kernels($model, f64x8, f64)),
        ]
    };
    ($model:ident, f32) => {
        &[
            skyarm_model::for_each_kernel!(@batched batch_kernels($model, f32x8, f32)),
            skyarm_model::for_each_kernel!(@batched batch_kernels($model, f32x16, f32)),
        ]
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
            fused_f64: fused!($model, f64, f64),
            fused_f32: fused!($model, f32, f32),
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
