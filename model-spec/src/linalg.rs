//! Three-vectors and 3x3 matrices over any [`Scalar`], so that one piece of kinematics
//! serves the numeric reference (`f64`) and the symbolic generator (expression handles).

use core::ops::{Add, Mul, Neg, Sub};

/// The arithmetic the kinematics needs: a commutative ring with constants.
pub trait Scalar: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self> {
    fn constant(value: f64) -> Self;
    fn zero() -> Self {
        Self::constant(0.0)
    }
    fn one() -> Self {
        Self::constant(1.0)
    }
}

impl Scalar for f64 {
    fn constant(value: f64) -> Self {
        value
    }
}

/// A column vector of three scalars.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vec3<T>(pub [T; 3]);

/// A 3x3 matrix stored by rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat3<T>(pub [[T; 3]; 3]);

impl<T: Scalar> Vec3<T> {
    pub fn new(x: T, y: T, z: T) -> Self {
        Vec3([x, y, z])
    }
    pub fn zero() -> Self {
        Vec3([T::zero(); 3])
    }
    pub fn from_f64(v: [f64; 3]) -> Self {
        Vec3(v.map(T::constant))
    }
    /// The k-th unit vector.
    pub fn unit(k: usize) -> Self {
        let mut v = Self::zero();
        v.0[k] = T::one();
        v
    }
    pub fn dot(self, o: Self) -> T {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    pub fn cross(self, o: Self) -> Self {
        let [a, b, c] = self.0;
        let [x, y, z] = o.0;
        Vec3([b * z - c * y, c * x - a * z, a * y - b * x])
    }
    pub fn scale(self, s: T) -> Self {
        Vec3(self.0.map(|x| x * s))
    }
}

impl Vec3<f64> {
    /// The unit vector along `self`, or `None` when it is shorter than 1e-9: an axis that
    /// short is a typo, not a direction, and normalising it would amplify noise.
    pub fn direction(self) -> Option<Vec3<f64>> {
        let norm = self.norm();
        (norm > 1e-9).then(|| self.scale(1.0 / norm))
    }
    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
}

impl<T: Scalar> Add for Vec3<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Vec3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}

impl<T: Scalar> Sub for Vec3<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Vec3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}

impl<T: Scalar> Neg for Vec3<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Vec3(self.0.map(|x| -x))
    }
}

impl<T: Scalar> Mat3<T> {
    pub fn identity() -> Self {
        Self::from_f64([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    }
    pub fn from_f64(m: [[f64; 3]; 3]) -> Self {
        Mat3(m.map(|row| row.map(T::constant)))
    }
    pub fn transpose(self) -> Self {
        let m = self.0;
        Mat3([[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]])
    }
    pub fn column(self, k: usize) -> Vec3<T> {
        Vec3([self.0[0][k], self.0[1][k], self.0[2][k]])
    }
    pub fn mul_vec(self, v: Vec3<T>) -> Vec3<T> {
        Vec3(self.0.map(|row| Vec3(row).dot(v)))
    }
    /// `self^T v` without forming the transpose.
    pub fn tr_mul_vec(self, v: Vec3<T>) -> Vec3<T> {
        Vec3([self.column(0).dot(v), self.column(1).dot(v), self.column(2).dot(v)])
    }
    pub fn mul_mat(self, o: Self) -> Self {
        let cols = [o.column(0), o.column(1), o.column(2)];
        Mat3(self.0.map(|row| cols.map(|c| Vec3(row).dot(c))))
    }
    /// Rotation about x, y or z by an angle given by its sine and cosine, so that
    /// symbolic callers can pass shared trigonometric leaves.
    pub fn rotation(axis: usize, sin: T, cos: T) -> Self {
        let (o, z) = (T::one(), T::zero());
        Mat3(match axis {
            0 => [[o, z, z], [z, cos, -sin], [z, sin, cos]],
            1 => [[cos, z, sin], [z, o, z], [-sin, z, cos]],
            _ => [[cos, -sin, z], [sin, cos, z], [z, z, o]],
        })
    }
    /// The skew-symmetric matrix `[v]x` with `[v]x w = v x w`.
    pub fn skew(v: Vec3<T>) -> Self {
        let z = T::zero();
        let [x, y, w] = v.0;
        Mat3([[z, -w, y], [w, z, -x], [-y, x, z]])
    }
}

impl Mat3<f64> {
    /// `Rz(yaw) * Ry(pitch) * Rx(roll)`, the `rpy` convention of docs/spec.md.
    pub fn from_rpy(rpy: [f64; 3]) -> Self {
        let r = |k: usize, a: f64| Self::rotation(k, a.sin(), a.cos());
        r(2, rpy[2]).mul_mat(r(1, rpy[1])).mul_mat(r(0, rpy[0]))
    }
    /// The symmetric inertia matrix of `[ixx, iyy, izz, ixy, ixz, iyz]`.
    pub fn from_inertia(i: [f64; 6]) -> Self {
        let [xx, yy, zz, xy, xz, yz] = i;
        Mat3([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    }
}

impl<T: Scalar> Add for Mat3<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Mat3([0, 1, 2].map(|i| (Vec3(self.0[i]) + Vec3(o.0[i])).0))
    }
}

impl<T: Scalar> Sub for Mat3<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Mat3([0, 1, 2].map(|i| (Vec3(self.0[i]) - Vec3(o.0[i])).0))
    }
}

/// A rigid transform: `rot` is the orientation of the child frame in the parent,
/// `pos` the child origin in parent coordinates (a homogeneous transform `T_parent_child`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<T> {
    pub rot: Mat3<T>,
    pub pos: Vec3<T>,
}

impl<T: Scalar> Pose<T> {
    pub fn identity() -> Self {
        Pose { rot: Mat3::identity(), pos: Vec3::zero() }
    }
    pub fn from_f64(rot: Mat3<f64>, pos: Vec3<f64>) -> Self {
        Pose { rot: Mat3(rot.0.map(|r| r.map(T::constant))), pos: Vec3(pos.0.map(T::constant)) }
    }
    /// `self * child`: the child pose expressed in this pose's parent.
    pub fn compose(self, child: Self) -> Self {
        Pose { rot: self.rot.mul_mat(child.rot), pos: self.pos + self.rot.mul_vec(child.pos) }
    }
    /// A point given in the child frame, in parent coordinates.
    pub fn apply(self, p: Vec3<T>) -> Vec3<T> {
        self.pos + self.rot.mul_vec(p)
    }
}

impl Pose<f64> {
    /// `T^-1`: the parent frame seen from the child.
    pub fn inverse(self) -> Self {
        let rot = self.rot.transpose();
        Pose { rot, pos: -rot.mul_vec(self.pos) }
    }
    /// The pose of `xyz` and `rpy` (docs/spec.md: `Rz(y) Ry(p) Rx(r)`).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Pose { rot: Mat3::from_rpy(rpy), pos: Vec3(xyz) }
    }
    pub fn is_identity(&self) -> bool {
        *self == Pose::identity()
    }
}

/// Eigenvalues of a symmetric `n x n` matrix (row-major, overwritten) by cyclic Jacobi
/// rotations (Golub and Van Loan, Algorithm 8.5.3), ascending. Exact to round-off for
/// the small matrices here (inertia tensors, `G_w G_w^T`).
pub fn symmetric_eigenvalues(a: &mut [f64], n: usize) -> Vec<f64> {
    for _sweep in 0..100 {
        let off: f64 = (0..n).flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j))).map(|(i, j)| a[i * n + j].powi(2)).sum();
        let diag: f64 = (0..n).map(|i| a[i * n + i].powi(2)).sum();
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
            }
        }
    }
    let mut eig: Vec<f64> = (0..n).map(|i| a[i * n + i]).collect();
    eig.sort_by(f64::total_cmp);
    eig
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_successive_rotations() {
        let r = Mat3::from_rpy([0.3, -0.2, 0.9]);
        let rt_r = r.transpose().mul_mat(r);
        for i in 0..3 {
            for j in 0..3 {
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((rt_r.0[i][j] - expected).abs() < 1e-15);
            }
        }
        // Rx first: the x axis of the rotated frame only feels yaw and pitch.
        let x = r.column(0);
        let (p, y) = (-0.2f64, 0.9f64);
        let expected = [p.cos() * y.cos(), p.cos() * y.sin(), -p.sin()];
        for (got, want) in x.0.iter().zip(expected) {
            assert!((got - want).abs() < 1e-15);
        }
    }

    #[test]
    fn jacobi_eigenvalues_of_known_matrix() {
        // [[2,1,0],[1,2,0],[0,0,5]] has eigenvalues 1, 3, 5.
        let mut a = [2.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 5.0];
        let e = symmetric_eigenvalues(&mut a, 3);
        for (got, want) in e.iter().zip([1.0, 3.0, 5.0]) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
    }
}
