//! A compiled model for selection at run time: its sizes, spec text and kernels on slices
//! in one flat layout (the registry `skyarm-generated` lists, and the C and JSON interfaces
//! use). The slice adapters check lengths and write row-major.

use crate::Quantity;

/// Offsets of each quantity in the flat output of `evaluate` on slices:
/// `M` (nq x nq, rows), `c`, `g`, `J` (6 x nq), `Jdot`, `G_w` (6 x nu), `p_e` (3), `R_e` (3 x 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub nq: usize,
    pub nu: usize,
}

impl Layout {
    /// Where `quantity` (one of [`Quantity::ALL`]) sits in the flat output: after every
    /// quantity before it there.
    pub const fn range(&self, quantity: Quantity) -> core::ops::Range<usize> {
        assert!((quantity as usize) < Quantity::ALL.len(), "a quantity of evaluate's layout");
        let mut start = 0;
        let mut i = 0;
        while (Quantity::ALL[i] as usize) < quantity as usize {
            start += Quantity::ALL[i].entries(self.nq, self.nu);
            i += 1;
        }
        start..start + quantity.entries(self.nq, self.nu)
    }
    pub const fn mass_matrix(&self) -> core::ops::Range<usize> {
        self.range(Quantity::MassMatrix)
    }
    pub const fn coriolis(&self) -> core::ops::Range<usize> {
        self.range(Quantity::Coriolis)
    }
    pub const fn gravity(&self) -> core::ops::Range<usize> {
        self.range(Quantity::Gravity)
    }
    pub const fn jacobian(&self) -> core::ops::Range<usize> {
        self.range(Quantity::Jacobian)
    }
    pub const fn jacobian_dot(&self) -> core::ops::Range<usize> {
        self.range(Quantity::JacobianDot)
    }
    pub const fn allocation(&self) -> core::ops::Range<usize> {
        self.range(Quantity::Allocation)
    }
    pub const fn position(&self) -> core::ops::Range<usize> {
        self.range(Quantity::Position)
    }
    pub const fn rotation(&self) -> core::ops::Range<usize> {
        self.range(Quantity::Rotation)
    }
    /// Length of the whole flat output.
    pub const fn len(&self) -> usize {
        self.range(Quantity::ALL[Quantity::ALL.len() - 1]).end
    }
    pub const fn is_empty(&self) -> bool {
        false
    }
}

/// The flat output did not match the model: wrong `q`, `qd` or output length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LengthMismatch;

/// A kernel on slices: `(q, qd, out)`, `out` sized for its quantity (row-major).
pub type FlatKernel<T> = fn(&[T], &[T], &mut [T]) -> Result<(), LengthMismatch>;

/// One precision's kernels of a model on slices, for selection at run time. Each checks
/// the lengths (`q` and `qd` of `nq`, `out` of the quantity's size) and writes row-major.
#[derive(Clone, Copy, Debug)]
pub struct SliceKernels<T> {
    pub mass_matrix: FlatKernel<T>,
    pub coriolis: FlatKernel<T>,
    pub gravity: FlatKernel<T>,
    /// `c + g` in one pass.
    pub nonlinear_effects: FlatKernel<T>,
    pub jacobian: FlatKernel<T>,
    pub jacobian_dot: FlatKernel<T>,
    /// Reads only `q[3..6]`.
    pub allocation: FlatKernel<T>,
    /// `p_e` then `R_e` (12 values).
    pub end_effector: FlatKernel<T>,
    /// Every quantity, in the flat [`Layout`].
    pub evaluate: FlatKernel<T>,
}

/// A batched kernel on slices: `(simd, q, qd, out)`, structure of arrays: coordinate `i` of
/// state `l` at `q[i * lanes + l]`, each output entry's `lanes` values side by side in the
/// same order (row-major entries, `out` of the quantity's size times `lanes`).
pub type BatchKernel<T> = fn(crate::Simd, &[T], &[T], &mut [T]) -> Result<(), LengthMismatch>;

/// One width's batched kernels of a model on slices (README, "Batched kernels").
#[derive(Clone, Copy, Debug)]
pub struct BatchKernels<T> {
    /// States per call.
    pub lanes: usize,
    pub mass_matrix: BatchKernel<T>,
    /// `c + g`.
    pub nonlinear_effects: BatchKernel<T>,
    pub jacobian: BatchKernel<T>,
    /// Every quantity, in the flat [`Layout`] (each entry `lanes` wide).
    pub evaluate: BatchKernel<T>,
}

/// A compiled model.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    pub name: &'static str,
    pub nq: usize,
    pub nu: usize,
    pub spec_hash: u64,
    /// The spec's text (compiled in: no command reads the file it came from).
    pub spec: &'static str,
    /// The URDF the spec refers to, empty when none (`Robot::URDF`).
    pub urdf: &'static str,
    pub f64: SliceKernels<f64>,
    pub f32: SliceKernels<f32>,
    /// The batched kernels by width (4 and 8 lanes of f64, 8 and 16 of f32); empty where
    /// the crate was built without its `batched` feature.
    pub batched_f64: &'static [BatchKernels<f64>],
    pub batched_f32: &'static [BatchKernels<f32>],
}

impl ModelInfo {
    pub const fn layout(&self) -> Layout {
        Layout { nq: self.nq, nu: self.nu }
    }
}
