//! The interface between a compiled skyarm model and the code that uses it.
//!
//! `skyarm-codegen` turns a spec into a module of straight-line kernels; that module also
//! defines a unit type `Model` implementing [`Robot`] (sizes, the spec's text, the constants
//! a controller reads) and [`Kernels`] for `f64` and `f32`. A controller generic over
//! `M: Robot<NQ, NU>` then has the whole model compiled in: nothing is read from a file at
//! run time. Coordinates, frames and layouts are those of docs/spec.md:
//! `q = [x, y, z, phi, theta, psi, q_1 .. q_n]`, matrices as arrays of rows.
//!
//! `no_std`, no heap. With the default `nalgebra` feature, [`nalgebra_kernels`] gives the same
//! kernels on nalgebra's `SVector`/`SMatrix`.
//!
//! Depends on libm (and nalgebra with its default feature) only: the firmware links it.

#![no_std]

#[cfg(feature = "std")]
extern crate std;

pub mod cholesky;
pub mod derivatives;
#[cfg(target_arch = "x86_64")]
pub mod fused;
pub mod kernel_table;
pub mod lanes;
pub mod quantity;
mod real;
pub mod registry;
pub mod simd;
pub mod trig;

#[cfg(feature = "nalgebra")]
pub mod nalgebra_kernels;

pub use lanes::{Isa, Lanes, Simd};
pub use quantity::Quantity;
pub use real::Real;

/// Everything `evaluate` computes at one state (docs/spec.md, "Quantities"). `repr(C)`, all
/// fields of `T` in the order of [`registry::Layout`]: its memory is that flat layout, so the
/// slice and C interfaces have `evaluate_into` write straight into the caller's buffer.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Quantities<T, const NQ: usize, const NU: usize> {
    /// `M(q)`, `nq x nq`.
    pub mass_matrix: [[T; NQ]; NQ],
    /// `c(q, qd) = C(q, qd) qd`.
    pub coriolis: [T; NQ],
    /// `g(q)`.
    pub gravity: [T; NQ],
    /// `J(q)`, `6 x nq`, `[p_e_dot; omega_e] = J qd` in W.
    pub jacobian: [[T; NQ]; 6],
    pub jacobian_dot: [[T; NQ]; 6],
    /// `G_w(eta)`, `6 x nu`.
    pub allocation: [[T; NU]; 6],
    /// `p_e` in W.
    pub position: [T; 3],
    /// `R_e`, rows.
    pub rotation: [[T; 3]; 3],
}

impl<T: Real, const NQ: usize, const NU: usize> Quantities<T, NQ, NU> {
    /// Every entry zero (a buffer for `Kernels::evaluate_into`).
    pub fn zeros() -> Self {
        Self::filled(T::ZERO)
    }
}

impl<T: Copy, const NQ: usize, const NU: usize> Quantities<T, NQ, NU> {
    /// Every entry `x` (`Lanes::splat(0.0)`: a buffer for the batched `evaluate_into`).
    pub const fn filled(x: T) -> Self {
        Quantities {
            mass_matrix: [[x; NQ]; NQ],
            coriolis: [x; NQ],
            gravity: [x; NQ],
            jacobian: [[x; NQ]; 6],
            jacobian_dot: [[x; NQ]; 6],
            allocation: [[x; NU]; 6],
            position: [x; 3],
            rotation: [[x; 3]; 3],
        }
    }
}

/// The spec's numbers a controller needs, in SI units and the frames of docs/spec.md.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters<const NQ: usize, const NU: usize> {
    /// Gravity in W, m/s^2.
    pub gravity: [f64; 3],
    pub base_mass: f64,
    /// The base's centre of mass in R, m (`base.com`: zero unless the spec moves it off R's
    /// origin, which is the point `q[0..3]` places).
    pub base_com: [f64; 3],
    /// Base and arm, kg.
    pub total_mass: f64,
    /// Viscous damping per generalized coordinate: `d(qd) = diag(damping) qd`.
    pub damping: [f64; NQ],
    /// `[lower, upper]` per coordinate; `None` for the base and for joints without limits.
    pub limits: [Option<[f64; 2]>; NQ],
    /// Rotor thrust and drag constants: thrust `k_f u`, drag moment `k_d u` per input `u`.
    pub k_f: f64,
    pub k_d: f64,
    /// Bounds on each rotor input `u` (squared speed, rad^2/s^2); `u_max` may be infinite.
    pub u_min: f64,
    pub u_max: f64,
    /// Each rotor's position in R (m), from R's origin, its unit thrust
    /// axis in R, and its spin (+1 or -1).
    pub rotor_positions: [[f64; 3]; NU],
    pub rotor_axes: [[f64; 3]; NU],
    pub rotor_spins: [f64; NU],
}

impl<const NQ: usize, const NU: usize> Parameters<NQ, NU> {
    /// Arm joints.
    pub const fn joints(&self) -> usize {
        NQ - 6
    }
    /// The largest distance of a rotor from the base's z axis, m.
    pub fn rotor_reach(&self) -> f64 {
        self.rotor_positions.iter().map(|p| libm::sqrt(p[0] * p[0] + p[1] * p[1])).fold(0.0, f64::max)
    }
}

/// The generated functions' pattern of the kernel table: every callback of
/// [`for_each_kernel!`] matches its rows with this.
macro_rules! kernels_trait {
    (() $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        /// One precision's kernels of a compiled model: straight-line, no heap, no panics;
        /// the rows of the kernel table ([`kernel_table`]).
        pub trait Kernels<T, const NQ: usize, const NU: usize> {
            $(
                #[doc = $doc]
                fn $name($($arg: &[T; $len]),*) -> $crate::kernel_output!(T; $($output)*);
                // A result returned by value and then copied into memory the caller did not
                // just allocate costs a copy of the whole output, whose loads wait on the
                // kernel's stores (README, "Benchmarks"): the slice and C interfaces and the
                // controller call this one.
                #[doc = concat!("[`Kernels::", stringify!($name), "`] written into the caller's `out`.")]
                fn $into($($arg: &[T; $len],)* out: &mut $crate::kernel_output!(T; $($output)*));
            )*
        }
    };
}

for_each_kernel!(kernels_trait);

/// A compiled model: `NQ = 6 + joints` coordinates, `NU` rotors, kernels in both precisions.
pub trait Robot<const NQ: usize, const NU: usize>: Kernels<f64, NQ, NU> + Kernels<f32, NQ, NU> + Send + Sync + 'static {
    /// The spec's `name`.
    const NAME: &'static str;
    /// The spec's whole text, so that a program can rebuild the full model (for a simulator's
    /// plant, say) from the binary alone.
    const SPEC: &'static str;
    /// The URDF the spec refers to (`urdf.file`), empty when it has none: with `SPEC` all a
    /// program needs to rebuild the model (`skyarm_spec::parse_compiled`).
    const URDF: &'static str;
    /// FNV-1a 64 of [`Robot::SPEC`] (and of the URDF's text, when there is one).
    const SPEC_HASH: u64;
    const PARAMETERS: Parameters<NQ, NU>;
}

/// Code generic over the model, called with a model chosen at run time (by name, say): the
/// compiled-model registry calls `visit` with the model's type and sizes.
pub trait Visitor {
    type Output;
    fn visit<M: Robot<NQ, NU>, const NQ: usize, const NU: usize>(self) -> Self::Output;
}

/// The `Model` type of a generated module and its trait implementations: expanded at the end
/// of every module `skyarm-codegen` emits, which defines `NAME`, `SPEC`, `SPEC_HASH`,
/// `PARAMETERS`, `NQ`, `NU` and the `f64` and `f32` kernel modules.
#[macro_export]
macro_rules! compiled_model {
    () => {
        /// This model, for code generic over [`skyarm_model::Robot`].
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct Model;

        impl $crate::Robot<NQ, NU> for Model {
            const NAME: &'static str = NAME;
            const SPEC: &'static str = SPEC;
            const URDF: &'static str = URDF;
            const SPEC_HASH: u64 = SPEC_HASH;
            const PARAMETERS: $crate::Parameters<NQ, NU> = PARAMETERS;
        }

        $crate::for_each_kernel!(@crate forward_kernels(f64));
        $crate::for_each_kernel!(@crate forward_kernels(f32));
    };
}

/// `Kernels<$p>` of a generated module's `Model`: each kernel forwards to the precision
/// module's function of the same name.
#[doc(hidden)]
#[macro_export]
macro_rules! forward_kernels {
    (($p:ident) $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        impl $crate::Kernels<::core::primitive::$p, NQ, NU> for Model {
            $(
                #[inline]
                fn $name($($arg: &[::core::primitive::$p; $len]),*) -> $crate::kernel_output!(::core::primitive::$p; $($output)*) {
                    $p::$name($($arg),*)
                }
                #[inline]
                fn $into($($arg: &[::core::primitive::$p; $len],)* out: &mut $crate::kernel_output!(::core::primitive::$p; $($output)*)) {
                    $p::$into($($arg,)* out)
                }
            )*
        }
    };
}

/// The `Model` of a generated module's `fused` module (README, "Fused kernels"): the same
/// [`Robot`], its [`Kernels`] those of the module's `f64` and `f32`.
#[cfg(target_arch = "x86_64")]
#[macro_export]
macro_rules! fused_model {
    () => {
        /// This model with the fused kernels where the CPU has FMA.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct Model;

        impl $crate::Robot<NQ, NU> for Model {
            const NAME: &'static str = super::NAME;
            const SPEC: &'static str = super::SPEC;
            const URDF: &'static str = super::URDF;
            const SPEC_HASH: u64 = super::SPEC_HASH;
            const PARAMETERS: $crate::Parameters<NQ, NU> = super::PARAMETERS;
        }

        $crate::for_each_kernel!(@crate forward_kernels(f64));
        $crate::for_each_kernel!(@crate forward_kernels(f32));
    };
}

/// A `fused` module's functions in precision `$p`: each calls the fused kernel of the same
/// name (module `fma`) where [`fused::available`] says the CPU has FMA (asked once, then one
/// load and a predicted branch per call), and the portable one elsewhere.
#[cfg(target_arch = "x86_64")]
#[doc(hidden)]
#[macro_export]
macro_rules! fused_dispatch {
    (($p:ident) $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        $(
            #[doc = $doc]
            #[inline]
            pub fn $name($($arg: &[Real; $len]),*) -> $crate::kernel_output!(Real; $($output)*) {
                if $crate::fused::available() {
                    // SAFETY: the CPU has FMA, the fused kernel's one target feature.
                    unsafe { fma::$name($($arg),*) }
                } else {
                    super::super::$p::$name($($arg),*)
                }
            }
            #[doc = concat!("[`", stringify!($name), "`] written into the caller's `out`.")]
            #[inline]
            pub fn $into($($arg: &[Real; $len],)* out: &mut $crate::kernel_output!(Real; $($output)*)) {
                if $crate::fused::available() {
                    // SAFETY: as above.
                    unsafe { fma::$into($($arg,)* out) }
                } else {
                    super::super::$p::$into($($arg,)* out)
                }
            }
        )*
    };
}
