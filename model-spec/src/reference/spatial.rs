//! Spatial vector algebra (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2),
//! stored as 3-vector pairs rather than 6x6 matrices: the same maths, a fraction of the flops.

use core::ops::Add;

use crate::linalg::{Mat3, Pose, Scalar, Vec3};

/// A spatial motion vector `(omega, v)`: `v` is the velocity of the point at the frame origin.
/// Over any [`Scalar`] (`f64`; dual numbers for derivatives, `dual.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T = f64> {
    pub angular: Vec3<T>,
    pub linear: Vec3<T>,
}

/// A spatial force `(n, f)`: `n` is the moment about the frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T = f64> {
    pub moment: Vec3<T>,
    pub force: Vec3<T>,
}

impl Motion {
    pub const ZERO: Motion = Motion { angular: Vec3([0.0; 3]), linear: Vec3([0.0; 3]) };

    /// The same motion over another scalar type.
    pub fn lift<T: Scalar>(self) -> Motion<T> {
        Motion { angular: Vec3::from_f64(self.angular.0), linear: Vec3::from_f64(self.linear.0) }
    }
}

impl<T: Scalar> Motion<T> {
    pub fn zero() -> Motion<T> {
        Motion { angular: Vec3::zero(), linear: Vec3::zero() }
    }
    pub fn scale(self, s: T) -> Motion<T> {
        Motion { angular: self.angular.scale(s), linear: self.linear.scale(s) }
    }
    /// `crm(self) m` (eq. 2.31): the motion cross product `self x m`.
    pub fn cross_motion(self, m: Motion<T>) -> Motion<T> {
        Motion { angular: self.angular.cross(m.angular), linear: self.angular.cross(m.linear) + self.linear.cross(m.angular) }
    }
    /// `crf(self) f` (eq. 2.32): the force cross product `self x* f`.
    pub fn cross_force(self, f: Force<T>) -> Force<T> {
        Force { moment: self.angular.cross(f.moment) + self.linear.cross(f.force), force: self.angular.cross(f.force) }
    }
    /// The power `self . f`.
    pub fn dot(self, f: Force<T>) -> T {
        self.angular.dot(f.moment) + self.linear.dot(f.force)
    }
}

impl Force {
    pub const ZERO: Force = Force { moment: Vec3([0.0; 3]), force: Vec3([0.0; 3]) };
}

impl<T: Scalar> Force<T> {
    pub fn zero() -> Force<T> {
        Force { moment: Vec3::zero(), force: Vec3::zero() }
    }
}

impl<T: Scalar> Add for Motion<T> {
    type Output = Motion<T>;
    fn add(self, o: Motion<T>) -> Motion<T> {
        Motion { angular: self.angular + o.angular, linear: self.linear + o.linear }
    }
}

impl<T: Scalar> Add for Force<T> {
    type Output = Force<T>;
    fn add(self, o: Force<T>) -> Force<T> {
        Force { moment: self.moment + o.moment, force: self.force + o.force }
    }
}

impl Add for RigidInertia {
    type Output = RigidInertia;
    fn add(self, o: RigidInertia) -> RigidInertia {
        RigidInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

/// A Plücker transform `X` from parent to child coordinates (eq. 2.24): `E` rotates parent
/// coordinates into child ones, `r` is the child origin in parent coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<T = f64> {
    pub e: Mat3<T>,
    pub r: Vec3<T>,
}

impl<T: Scalar> Transform<T> {
    /// From the homogeneous transform `T_parent_child` (child pose in the parent).
    pub fn from_pose(p: Pose<T>) -> Transform<T> {
        Transform { e: p.rot.transpose(), r: p.pos }
    }
    /// `X m`: a motion in parent coordinates, in child coordinates.
    pub fn apply_motion(&self, m: Motion<T>) -> Motion<T> {
        Motion { angular: self.e.mul_vec(m.angular), linear: self.e.mul_vec(m.linear - self.r.cross(m.angular)) }
    }
    /// `X^T f`: a force in child coordinates, in parent coordinates.
    pub fn transpose_apply_force(&self, f: Force<T>) -> Force<T> {
        let force = self.e.tr_mul_vec(f.force);
        Force { moment: self.e.tr_mul_vec(f.moment) + self.r.cross(force), force }
    }
}

impl Transform {
    /// `X^T I X`: a rigid-body inertia in child coordinates, in parent coordinates.
    pub fn transpose_apply_inertia(&self, i: &RigidInertia) -> RigidInertia {
        if i.mass == 0.0 {
            return RigidInertia::ZERO;
        }
        let com_child = i.first_moment.scale(1.0 / i.mass);
        let about_com = i.rotational - shift(i.mass, com_child);
        let com_parent = self.e.tr_mul_vec(com_child) + self.r;
        let rotated = self.e.transpose().mul_mat(about_com).mul_mat(self.e);
        RigidInertia { mass: i.mass, first_moment: com_parent.scale(i.mass), rotational: rotated + shift(i.mass, com_parent) }
    }
}

/// Parallel-axis term `m (|c|^2 1 - c c^T)` (eq. 2.63).
fn shift(mass: f64, c: Vec3<f64>) -> Mat3<f64> {
    let cc = c.dot(c);
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = mass * (if i == j { cc } else { 0.0 } - c.0[i] * c.0[j]);
        }
    }
    Mat3(out)
}

/// A rigid-body spatial inertia (eq. 2.62) as mass `m`, first moment `h = m c` and the
/// rotational inertia `Ibar` about the frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia {
    pub mass: f64,
    pub first_moment: Vec3<f64>,
    pub rotational: Mat3<f64>,
}

impl RigidInertia {
    pub const ZERO: RigidInertia = RigidInertia { mass: 0.0, first_moment: Vec3([0.0; 3]), rotational: Mat3([[0.0; 3]; 3]) };

    /// A body of mass `mass` with centre of mass `com` and inertia `about_com` about it.
    pub fn new(mass: f64, com: Vec3<f64>, about_com: Mat3<f64>) -> RigidInertia {
        RigidInertia { mass, first_moment: com.scale(mass), rotational: about_com + shift(mass, com) }
    }
    /// `I m` = `(Ibar omega + h x v, m v - h x omega)`.
    pub fn apply<T: Scalar>(&self, m: Motion<T>) -> Force<T> {
        let (rotational, first_moment) = (Mat3::<T>::from_f64(self.rotational.0), Vec3::<T>::from_f64(self.first_moment.0));
        Force {
            moment: rotational.mul_vec(m.angular) + first_moment.cross(m.linear),
            force: m.linear.scale(T::constant(self.mass)) - first_moment.cross(m.angular),
        }
    }
    pub fn add(&self, o: &RigidInertia) -> RigidInertia {
        RigidInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_transform_preserves_kinetic_energy() {
        let pose = Pose { rot: Mat3::from_rpy([0.3, -0.5, 1.1]), pos: Vec3::new(0.2, -0.1, 0.4) };
        let x = Transform::from_pose(pose);
        let child = RigidInertia::new(1.3, Vec3::new(0.1, 0.05, -0.2), Mat3::from_inertia([0.02, 0.03, 0.025, 0.001, -0.002, 0.003]));
        let v_parent = Motion { angular: Vec3::new(0.7, -0.3, 0.2), linear: Vec3::new(-0.4, 0.9, 0.1) };
        let v_child = x.apply_motion(v_parent);
        let energy_child = 0.5 * v_child.dot(child.apply(v_child));
        let parent = x.transpose_apply_inertia(&child);
        let energy_parent = 0.5 * v_parent.dot(parent.apply(v_parent));
        assert!((energy_child - energy_parent).abs() < 1e-15 * energy_child.abs().max(1.0));
    }
}
