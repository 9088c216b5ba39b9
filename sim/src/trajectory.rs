//! Desired end-effector trajectories, smooth to the third derivative (the paper asks for
//! C3, Sec. 3): every profile is driven by the septic smoothstep
//! `s(x) = 35 x^4 - 84 x^5 + 70 x^6 - 20 x^7`, whose velocity, acceleration and jerk vanish
//! at both ends.

use skyarm_controller::Desired;

/// `s, s', s''` of the septic smoothstep at `x` in [0, 1] (clamped outside).
pub fn smoothstep(x: f64) -> (f64, f64, f64) {
    if x <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if x >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let s = x.powi(4) * (35.0 - 84.0 * x + 70.0 * x * x - 20.0 * x.powi(3));
    let ds = 140.0 * x.powi(3) * (1.0 - x).powi(3);
    let dds = 420.0 * x * x * (1.0 - x).powi(2) * (1.0 - 2.0 * x);
    (s, ds, dds)
}

/// A trajectory: the desired state at time `t`.
#[derive(Clone, Debug, PartialEq)]
pub enum Trajectory {
    /// Hold `position`, turn by `angle` about the end-effector's own y axis (experiment I).
    TurnInPlace { position: [f64; 3], rotation: [[f64; 3]; 3], angle: f64, start: f64, duration: f64 },
    /// Translate by `offset` with constant orientation (experiment II).
    Translate { position: [f64; 3], rotation: [[f64; 3]; 3], offset: [f64; 3], start: f64, duration: f64 },
    /// A figure eight in the horizontal plane, `x = a sin(phi)`, `y = b sin(2 phi) / 2`,
    /// `phi = 2 pi loops s(t / duration)` (experiment III).
    Eight { position: [f64; 3], rotation: [[f64; 3]; 3], a: f64, b: f64, loops: f64, start: f64, duration: f64 },
}

fn rotation_about_y(r: &[[f64; 3]; 3], angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    let ry = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| r[i][k] * ry[k][j]).sum();
        }
    }
    out
}

impl Trajectory {
    pub fn duration(&self) -> f64 {
        match *self {
            Trajectory::TurnInPlace { start, duration, .. }
            | Trajectory::Translate { start, duration, .. }
            | Trajectory::Eight { start, duration, .. } => start + duration,
        }
    }

    pub fn at(&self, t: f64) -> Desired {
        match *self {
            Trajectory::TurnInPlace { position, rotation, angle, start, duration } => {
                let (s, ds, dds) = smoothstep((t - start) / duration);
                let r = rotation_about_y(&rotation, angle * s);
                let (w, dw) = (angle * ds / duration, angle * dds / (duration * duration));
                // omega = R_d (0, w, 0): the y column of R_d.
                let y = [r[0][1], r[1][1], r[2][1]];
                Desired {
                    position,
                    velocity: [0.0; 3],
                    acceleration: [0.0; 3],
                    rotation: r,
                    angular_velocity: y.map(|v| v * w),
                    angular_acceleration: y.map(|v| v * dw),
                }
            }
            Trajectory::Translate { position, rotation, offset, start, duration } => {
                let (s, ds, dds) = smoothstep((t - start) / duration);
                let p = [0, 1, 2].map(|i| position[i] + offset[i] * s);
                let v = offset.map(|o| o * ds / duration);
                let a = offset.map(|o| o * dds / (duration * duration));
                Desired { position: p, velocity: v, acceleration: a, rotation, angular_velocity: [0.0; 3], angular_acceleration: [0.0; 3] }
            }
            Trajectory::Eight { position, rotation, a, b, loops, start, duration } => {
                let (s, ds, dds) = smoothstep((t - start) / duration);
                let k = 2.0 * std::f64::consts::PI * loops;
                let (phi, dphi, ddphi) = (k * s, k * ds / duration, k * dds / (duration * duration));
                let (sp, cp) = phi.sin_cos();
                let (s2, c2) = (2.0 * phi).sin_cos();
                let p = [position[0] + a * sp, position[1] + 0.5 * b * s2, position[2]];
                let v = [a * cp * dphi, b * c2 * dphi, 0.0];
                let acc = [a * (cp * ddphi - sp * dphi * dphi), b * (c2 * ddphi - 2.0 * s2 * dphi * dphi), 0.0];
                Desired {
                    position: p,
                    velocity: v,
                    acceleration: acc,
                    rotation,
                    angular_velocity: [0.0; 3],
                    angular_acceleration: [0.0; 3],
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_derivatives_match_differences() {
        for i in 1..100 {
            let x = i as f64 / 100.0;
            let h = 1e-6;
            let (_, ds, dds) = smoothstep(x);
            let fd1 = (smoothstep(x + h).0 - smoothstep(x - h).0) / (2.0 * h);
            let fd2 = (smoothstep(x + h).1 - smoothstep(x - h).1) / (2.0 * h);
            assert!((fd1 - ds).abs() < 1e-7 && (fd2 - dds).abs() < 1e-6, "x = {x}");
        }
        assert_eq!(smoothstep(0.0), (0.0, 0.0, 0.0));
        assert_eq!(smoothstep(1.0), (1.0, 0.0, 0.0));
    }

    #[test]
    fn trajectories_are_consistent_with_their_derivatives() {
        let r = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for traj in [
            Trajectory::Translate { position: [0.0, 0.0, 1.0], rotation: r, offset: [2.0, 0.0, 0.0], start: 1.0, duration: 8.0 },
            Trajectory::Eight { position: [0.0, 0.0, 1.0], rotation: r, a: 1.0, b: 0.5, loops: 1.0, start: 1.0, duration: 10.0 },
        ] {
            for i in 1..50 {
                let t = 0.2 * i as f64;
                let h = 1e-5;
                let (p, m) = (traj.at(t + h), traj.at(t - h));
                let d = traj.at(t);
                for k in 0..3 {
                    assert!(((p.position[k] - m.position[k]) / (2.0 * h) - d.velocity[k]).abs() < 1e-6);
                    assert!(((p.velocity[k] - m.velocity[k]) / (2.0 * h) - d.acceleration[k]).abs() < 1e-5);
                }
            }
        }
    }
}
