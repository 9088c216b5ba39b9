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

/// Every [`Kernels`] implementation on nalgebra types (a blanket implementation).
pub trait MatrixKernels<T: Scalar, const NQ: usize, const NU: usize>: Kernels<T, NQ, NU> {
    fn mass_matrix_of(q: &SVector<T, NQ>) -> SMatrix<T, NQ, NQ> {
        rows(Self::mass_matrix(&q.clone().into()))
    }
    fn coriolis_of(q: &SVector<T, NQ>, qd: &SVector<T, NQ>) -> SVector<T, NQ> {
        Self::coriolis(&q.clone().into(), &qd.clone().into()).into()
    }
    fn gravity_of(q: &SVector<T, NQ>) -> SVector<T, NQ> {
        Self::gravity(&q.clone().into()).into()
    }
    fn nonlinear_effects_of(q: &SVector<T, NQ>, qd: &SVector<T, NQ>) -> SVector<T, NQ> {
        Self::nonlinear_effects(&q.clone().into(), &qd.clone().into()).into()
    }
    fn jacobian_of(q: &SVector<T, NQ>) -> SMatrix<T, 6, NQ> {
        rows(Self::jacobian(&q.clone().into()))
    }
    fn jacobian_dot_of(q: &SVector<T, NQ>, qd: &SVector<T, NQ>) -> SMatrix<T, 6, NQ> {
        rows(Self::jacobian_dot(&q.clone().into(), &qd.clone().into()))
    }
    fn allocation_of(eta: &Vector3<T>) -> SMatrix<T, 6, NU> {
        rows(Self::allocation(&eta.clone().into()))
    }
    /// `(p_e, R_e)`.
    fn end_effector_of(q: &SVector<T, NQ>) -> (Vector3<T>, Matrix3<T>) {
        let (p, r) = Self::end_effector(&q.clone().into());
        (p.into(), rows(r))
    }
}

impl<T: Scalar, const NQ: usize, const NU: usize, K: Kernels<T, NQ, NU>> MatrixKernels<T, NQ, NU> for K {}
