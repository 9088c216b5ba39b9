//! The kernels on nalgebra's fixed-size types: `SVector<T, NQ>` in, `SMatrix` of the
//! quantity's shape out. nalgebra stores columns, the kernels write rows, so a matrix is the
//! transpose of the kernel's array reinterpreted (a copy of its entries, no arithmetic).
//!
//! ```ignore
//! use skyarm_model::nalgebra_kernels::MatrixKernels;
//! let m = tilthex_arm4::Model::mass_matrix_of(&q); // SMatrix<f64, 10, 10>
//! ```

use nalgebra::{Matrix3, SMatrix, SVector, Scalar, Vector3};

use crate::Kernels;

fn rows<T: Scalar, const R: usize, const C: usize>(rows: [[T; C]; R]) -> SMatrix<T, R, C> {
    SMatrix::<T, C, R>::from_data(nalgebra::ArrayStorage(rows)).transpose()
}

/// A kernel's output on nalgebra types: matrices and vectors as `SMatrix`, the pose as
/// `(Vector3, Matrix3)`, `evaluate`'s `Quantities` as they are.
macro_rules! nalgebra_output {
    ($t:ty; matrix $r:tt $c:tt) => { SMatrix<$t, $r, $c> };
    ($t:ty; vector $n:tt) => { SVector<$t, $n> };
    ($t:ty; pose) => { (Vector3<$t>, Matrix3<$t>) };
    ($t:ty; quantities) => { crate::Quantities<$t, NQ, NU> };
}

/// The kernel's array output as [`nalgebra_output!`]'s type.
macro_rules! to_nalgebra {
    ($value:expr; matrix $r:tt $c:tt) => {
        rows($value)
    };
    ($value:expr; vector $n:tt) => {
        $value.into()
    };
    ($value:expr; pose) => {{
        let (p, r) = $value;
        (p.into(), rows(r))
    }};
    ($value:expr; quantities) => {
        $value
    };
}

macro_rules! matrix_kernels {
    (() $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        /// Every [`Kernels`] implementation on nalgebra types (a blanket implementation), one
        /// function per row of the kernel table.
        pub trait MatrixKernels<T: Scalar, const NQ: usize, const NU: usize>: Kernels<T, NQ, NU> {
            $(
                #[doc = concat!("[`Kernels::", stringify!($name), "`] on nalgebra types.")]
                fn $of($($arg: &SVector<T, $len>),*) -> nalgebra_output!(T; $($output)*) {
                    to_nalgebra!(Self::$name($(&$arg.clone().into()),*); $($output)*)
                }
            )*
        }
    };
}

crate::for_each_kernel!(matrix_kernels);

impl<T: Scalar, const NQ: usize, const NU: usize, K: Kernels<T, NQ, NU>> MatrixKernels<T, NQ, NU> for K {}
