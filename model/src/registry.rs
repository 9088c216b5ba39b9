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

macro_rules! slice_kernels {
    (() $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        /// One precision's kernels of a model on slices, for selection at run time, one per
        /// row of the kernel table. Each checks the lengths (`q` and `qd` of `nq`, `out` of
        /// the output's size) and writes row-major; a kernel of `eta` reads `q[3..6]`, the
        /// pose is `p_e` then `R_e` (12 values), `evaluate` the flat [`Layout`].
        #[derive(Clone, Copy, Debug)]
        pub struct SliceKernels<T> {
            $(
                #[doc = $doc]
                pub $name: FlatKernel<T>,
            )*
        }
    };
}

crate::for_each_kernel!(slice_kernels);

/// A batched kernel on slices: `(simd, q, qd, out)`, structure of arrays: coordinate `i` of
/// state `l` at `q[i * lanes + l]`, each output entry's `lanes` values side by side in the
/// same order (row-major entries, `out` of the quantity's size times `lanes`).
pub type BatchKernel<T> = fn(crate::Simd, &[T], &[T], &mut [T]) -> Result<(), LengthMismatch>;

macro_rules! batch_kernels {
    (() $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        /// One width's batched kernels of a model on slices (README, "Batched kernels"), one
        /// per row of the kernel table with a batched version (`evaluate` in the flat
        /// [`Layout`], each entry `lanes` wide).
        #[derive(Clone, Copy, Debug)]
        pub struct BatchKernels<T> {
            /// States per call.
            pub lanes: usize,
            $(
                #[doc = $doc]
                pub $name: BatchKernel<T>,
            )*
        }
    };
}

crate::for_each_kernel!(@batched batch_kernels);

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
    /// The fused kernels (README, "Fused kernels": fused multiply-adds where the CPU has FMA,
    /// the portable kernels elsewhere); `None` where the crate was built without its `fused`
    /// feature or off x86-64.
    pub fused_f64: Option<SliceKernels<f64>>,
    pub fused_f32: Option<SliceKernels<f32>>,
    /// The derivative kernels, `None` where the spec does not ask for them.
    pub derivatives_f64: Option<DerivativeKernels<f64>>,
    pub derivatives_f32: Option<DerivativeKernels<f32>>,
}

impl ModelInfo {
    pub const fn layout(&self) -> Layout {
        Layout { nq: self.nq, nu: self.nu }
    }
}

/// Why a derivative kernel on slices wrote nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DerivativeError {
    /// An input or the output has the wrong length.
    LengthMismatch,
    /// `M(q)` is not positive definite (in this precision): no forward dynamics.
    NotPositiveDefinite,
}

impl core::fmt::Display for DerivativeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            DerivativeError::LengthMismatch => "an input or the output has the wrong length for this model",
            DerivativeError::NotPositiveDefinite => "M(q) is not positive definite at this state",
        })
    }
}

/// A derivative kernel on slices: `(q, qd, qdd or w, out)`, `out` row-major in the order of
/// the kernel's struct (`skyarm_model::derivatives`).
pub type DerivativeKernel<T> = fn(&[T], &[T], &[T], &mut [T]) -> Result<(), DerivativeError>;

/// A derivative kernel's inputs as arrays: `q`, `qd`, and `qdd` or `w`.
pub type DerivativeInputs<'a, T, const NQ: usize, const N: usize> = (&'a [T; NQ], &'a [T; NQ], &'a [T; N]);

/// A derivative kernel's slices as arrays: `q` and `qd` of `NQ` entries, the third (`qdd`
/// or `w`) of `N`.
pub fn derivative_inputs<'a, T, const NQ: usize, const N: usize>(
    q: &'a [T],
    qd: &'a [T],
    third: &'a [T],
) -> Result<DerivativeInputs<'a, T, NQ, N>, DerivativeError> {
    match (q.try_into(), qd.try_into(), third.try_into()) {
        (Ok(q), Ok(qd), Ok(third)) => Ok((q, qd, third)),
        _ => Err(DerivativeError::LengthMismatch),
    }
}

/// A forward-dynamics kernel's `bool` (false: `M` not positive definite) as a result.
pub fn solved(ok: bool) -> Result<(), DerivativeError> {
    if ok { Ok(()) } else { Err(DerivativeError::NotPositiveDefinite) }
}

/// One precision's derivative kernels of a model whose spec asks for them
/// (`kernels: {derivatives: true}`), on slices.
#[derive(Clone, Copy, Debug)]
pub struct DerivativeKernels<T> {
    /// `(q, qd, qdd)` -> `[dtau_dq; dtau_dqd]`, `2 nq^2` values.
    pub rnea_derivatives: DerivativeKernel<T>,
    /// `(q, qd, w)` -> `[qdd; dqdd_dq; dqdd_dqd; dqdd_dw]`, `nq (1 + 2 nq + nw)` values.
    pub forward_dynamics_derivatives: DerivativeKernel<T>,
    /// `(q, qd, w)` -> `[A; B]`, `2 nq (2 nq + nw)` values.
    pub linearize: DerivativeKernel<T>,
}

/// `DERIVATIVE_KERNELS` of one precision's module of a generated model, expanded inside it
/// (`Some` when the model has derivative kernels: the slice adapters over its `*_into`).
#[macro_export]
macro_rules! derivative_kernels {
    (none) => {
        /// This model was generated without derivative kernels (its spec does not ask for
        /// them: `kernels: {derivatives: true}`).
        pub const DERIVATIVE_KERNELS: Option<$crate::registry::DerivativeKernels<Real>> = None;
    };
    (some) => {
        /// The derivative kernels on slices (the registry's).
        pub const DERIVATIVE_KERNELS: Option<$crate::registry::DerivativeKernels<Real>> = {
            use $crate::derivatives::{ForwardDynamicsDerivatives, InverseDynamicsDerivatives, Linearization};
            use $crate::registry::DerivativeError::LengthMismatch;
            use $crate::registry::{derivative_inputs, solved};
            Some($crate::registry::DerivativeKernels {
                rnea_derivatives: |q, qd, qdd, out| {
                    let (q, qd, qdd) = derivative_inputs::<Real, NQ, NQ>(q, qd, qdd)?;
                    rnea_derivatives_into(q, qd, qdd, InverseDynamicsDerivatives::from_flat_mut(out).ok_or(LengthMismatch)?);
                    Ok(())
                },
                forward_dynamics_derivatives: |q, qd, w, out| {
                    let (q, qd, w) = derivative_inputs::<Real, NQ, { super::NW }>(q, qd, w)?;
                    solved(forward_dynamics_derivatives_into(
                        q,
                        qd,
                        w,
                        ForwardDynamicsDerivatives::from_flat_mut(out).ok_or(LengthMismatch)?,
                    ))
                },
                linearize: |q, qd, w, out| {
                    let (q, qd, w) = derivative_inputs::<Real, NQ, { super::NW }>(q, qd, w)?;
                    solved(linearize_into(q, qd, w, Linearization::from_flat_mut(out).ok_or(LengthMismatch)?))
                },
            })
        };
    };
}
