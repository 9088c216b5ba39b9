//! Closed-form kernels of every model spec, generated at build time by `skyarm-codegen`
//! (see `build.rs`). Each model is a module named after its spec, with `f64` and `f32`
//! submodules of straight-line functions on fixed-size arrays: `mass_matrix`, `coriolis`,
//! `gravity`, `jacobian`, `jacobian_dot`, `allocation`, `end_effector` and the all-in-one
//! `evaluate`. No std, no heap, no panics in the kernels.
//!
//! [`MODELS`] lists the compiled models for run-time selection by name, with adapters on
//! slices in the flat layout of [`Layout`].

#![no_std]

/// Offsets of each quantity in the flat output of [`ModelInfo::evaluate_f64`]:
/// `M` (nq x nq, rows), `c`, `g`, `J` (6 x nq), `Jdot`, `G_w` (6 x nu), `p_e` (3), `R_e` (3 x 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub nq: usize,
    pub nu: usize,
}

impl Layout {
    pub const fn mass_matrix(&self) -> core::ops::Range<usize> {
        0..self.nq * self.nq
    }
    pub const fn coriolis(&self) -> core::ops::Range<usize> {
        let s = self.nq * self.nq;
        s..s + self.nq
    }
    pub const fn gravity(&self) -> core::ops::Range<usize> {
        let s = self.nq * self.nq + self.nq;
        s..s + self.nq
    }
    pub const fn jacobian(&self) -> core::ops::Range<usize> {
        let s = self.nq * self.nq + 2 * self.nq;
        s..s + 6 * self.nq
    }
    pub const fn jacobian_dot(&self) -> core::ops::Range<usize> {
        let s = self.nq * self.nq + 8 * self.nq;
        s..s + 6 * self.nq
    }
    pub const fn allocation(&self) -> core::ops::Range<usize> {
        let s = self.nq * self.nq + 14 * self.nq;
        s..s + 6 * self.nu
    }
    pub const fn position(&self) -> core::ops::Range<usize> {
        let s = self.nq * self.nq + 14 * self.nq + 6 * self.nu;
        s..s + 3
    }
    pub const fn rotation(&self) -> core::ops::Range<usize> {
        let s = self.nq * self.nq + 14 * self.nq + 6 * self.nu + 3;
        s..s + 9
    }
    /// Length of the whole flat output.
    pub const fn len(&self) -> usize {
        self.nq * self.nq + 14 * self.nq + 6 * self.nu + 12
    }
    pub const fn is_empty(&self) -> bool {
        false
    }
}

/// The flat output did not match the model: wrong `q`, `qd` or output length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LengthMismatch;

/// A kernel on slices: every quantity at `(q, qd)` into the flat [`Layout`].
pub type FlatKernel<T> = fn(&[T], &[T], &mut [T]) -> Result<(), LengthMismatch>;

/// A compiled model, for selection at run time.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    pub name: &'static str,
    pub nq: usize,
    pub nu: usize,
    pub spec_hash: u64,
    /// The spec file the model was compiled from (path at build time).
    pub spec_file: &'static str,
    /// Every quantity at `(q, qd)` in the flat [`Layout`], by the f64 kernels.
    pub evaluate_f64: FlatKernel<f64>,
    /// The same by the f32 kernels.
    pub evaluate_f32: FlatKernel<f32>,
    /// The same by the one-quantity f64 kernels (`mass_matrix`, `coriolis`, ...) instead of
    /// `evaluate`: the results must be identical, bit for bit (same expression graph).
    pub separate_f64: FlatKernel<f64>,
}

impl ModelInfo {
    pub const fn layout(&self) -> Layout {
        Layout { nq: self.nq, nu: self.nu }
    }
}

/// Finds a compiled model by its spec's name.
pub fn find(name: &str) -> Option<&'static ModelInfo> {
    MODELS.iter().find(|m| m.name == name)
}

fn copy_into<T: Copy>(out: &mut [T], at: &mut usize, values: &[T]) {
    if let Some(dst) = out.get_mut(*at..*at + values.len()) {
        dst.copy_from_slice(values);
    }
    *at += values.len();
}

macro_rules! flat_adapter {
    ($model:ident, $precision:ident, $real:ty) => {
        |q: &[$real], qd: &[$real], out: &mut [$real]| -> Result<(), LengthMismatch> {
            use $model::{NQ, NU};
            let layout = Layout { nq: NQ, nu: NU };
            let (Ok(q), Ok(qd)) = (<&[$real; NQ]>::try_from(q), <&[$real; NQ]>::try_from(qd)) else {
                return Err(LengthMismatch);
            };
            if out.len() != layout.len() {
                return Err(LengthMismatch);
            }
            let r = $model::$precision::evaluate(q, qd);
            let mut at = 0;
            copy_into(out, &mut at, r.mass_matrix.as_flattened());
            copy_into(out, &mut at, &r.coriolis);
            copy_into(out, &mut at, &r.gravity);
            copy_into(out, &mut at, r.jacobian.as_flattened());
            copy_into(out, &mut at, r.jacobian_dot.as_flattened());
            copy_into(out, &mut at, r.allocation.as_flattened());
            copy_into(out, &mut at, &r.position);
            copy_into(out, &mut at, r.rotation.as_flattened());
            Ok(())
        }
    };
}

macro_rules! separate_adapter {
    ($model:ident) => {
        |q: &[f64], qd: &[f64], out: &mut [f64]| -> Result<(), LengthMismatch> {
            use $model::f64 as k;
            use $model::{NQ, NU};
            let (Ok(q), Ok(qd)) = (<&[f64; NQ]>::try_from(q), <&[f64; NQ]>::try_from(qd)) else {
                return Err(LengthMismatch);
            };
            if out.len() != (Layout { nq: NQ, nu: NU }).len() {
                return Err(LengthMismatch);
            }
            let (position, rotation) = k::end_effector(q);
            let mut at = 0;
            copy_into(out, &mut at, k::mass_matrix(q).as_flattened());
            copy_into(out, &mut at, &k::coriolis(q, qd));
            copy_into(out, &mut at, &k::gravity(q));
            copy_into(out, &mut at, k::jacobian(q).as_flattened());
            copy_into(out, &mut at, k::jacobian_dot(q, qd).as_flattened());
            copy_into(out, &mut at, k::allocation(&[q[3], q[4], q[5]]).as_flattened());
            copy_into(out, &mut at, &position);
            copy_into(out, &mut at, rotation.as_flattened());
            Ok(())
        }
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
            spec_file: $model::SPEC_FILE,
            evaluate_f64: flat_adapter!($model, f64, f64),
            evaluate_f32: flat_adapter!($model, f32, f32),
            separate_f64: separate_adapter!($model),
        }),*];
    };
}

include!(concat!(env!("OUT_DIR"), "/models.rs"));
