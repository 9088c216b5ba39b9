//! The desired end-effector state the law tracks (eq. 12-13's `p_d, v_d, a_d, R_d, omega_d,
//! omegadot_d`), and its flat form for the C interface and the firmware's recorded inputs.

use skyarm_model::Real;

/// A desired end-effector state, everything in W.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Desired<T = f64> {
    pub position: [T; 3],
    pub velocity: [T; 3],
    pub acceleration: [T; 3],
    pub rotation: [[T; 3]; 3],
    pub angular_velocity: [T; 3],
    pub angular_acceleration: [T; 3],
}

impl<T: Real> Desired<T> {
    /// Holding `position` and `rotation` at rest.
    pub fn at_rest(position: [T; 3], rotation: [[T; 3]; 3]) -> Desired<T> {
        Desired {
            position,
            velocity: [T::ZERO; 3],
            acceleration: [T::ZERO; 3],
            rotation,
            angular_velocity: [T::ZERO; 3],
            angular_acceleration: [T::ZERO; 3],
        }
    }

    /// The 24 values in the order of the C interface and the firmware's recorded inputs:
    /// position, velocity, acceleration, rotation (rows), angular velocity, angular
    /// acceleration.
    pub fn to_array(&self) -> [T; 24] {
        let mut v = [T::ZERO; 24];
        let r = &self.rotation;
        let parts: [&[T]; 8] =
            [&self.position, &self.velocity, &self.acceleration, &r[0], &r[1], &r[2], &self.angular_velocity, &self.angular_acceleration];
        let mut at = 0;
        for part in parts {
            v[at..at + part.len()].copy_from_slice(part);
            at += part.len();
        }
        v
    }

    /// The inverse of [`Desired::to_array`].
    pub fn from_array(v: &[T; 24]) -> Desired<T> {
        let v3 = |at: usize| [v[at], v[at + 1], v[at + 2]];
        Desired {
            position: v3(0),
            velocity: v3(3),
            acceleration: v3(6),
            rotation: [v3(9), v3(12), v3(15)],
            angular_velocity: v3(18),
            angular_acceleration: v3(21),
        }
    }

    /// The same in another precision.
    pub fn cast<U: Real>(&self) -> Desired<U> {
        let v = |x: [T; 3]| x.map(|y| U::from_f64(y.to_f64()));
        Desired {
            position: v(self.position),
            velocity: v(self.velocity),
            acceleration: v(self.acceleration),
            rotation: self.rotation.map(v),
            angular_velocity: v(self.angular_velocity),
            angular_acceleration: v(self.angular_acceleration),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn desired_values_round_trip_in_their_documented_order() {
        let v: [f64; 24] = core::array::from_fn(|k| k as f64);
        let d = Desired::from_array(&v);
        assert_eq!(d.rotation[1], [12.0, 13.0, 14.0], "rotation rows from index 9");
        assert_eq!(d.angular_acceleration, [21.0, 22.0, 23.0]);
        assert_eq!(d.to_array(), v);
    }
}
