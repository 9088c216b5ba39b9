//! The secondary objectives of Sec. 3.2, minimised in the null space of the task (eq. 11,
//! 17): `z = -(grad H1 + grad H2 + grad H3) - K_N qd`. All gradients are analytic.
//!
//! - H1 (eq. 18), a level platform: `k1 / (2 m) sum_{roll, pitch} tan^2(gamma q)`,
//!   `gamma = pi / (2 k_phi_theta)`, a barrier that grows without bound at the maximum tilt.
//! - H2 (eq. 19), obstacle avoidance: the platform is wrapped in a virtual cylinder (axis
//!   z_R through the CoM); `H2 = k2 f(d)` with `d` the clearance to each obstacle and, as the
//!   paper asks, a virtual force whose magnitude is inverse to the distance:
//!   `f'(d) = -(1/d - 1/d_0)` inside the activation distance `d_0`, so
//!   `f(d) = ln(d_0 / d) + d / d_0 - 1`, zero (with its slope) at `d_0` and beyond. Its
//!   gradient acts on the base position and attitude. Inside `d_min` the force stops
//!   growing: `1/d` would ask for more acceleration than the rotors have just where losing
//!   control costs most.
//! - H3 (eq. 20), arm joint limits: `k3 / (2 m) sum tan^2(gamma_i (q_i - mid_i)) / gamma_i^2`
//!   over the limited joints, `gamma_i = pi / (upper - lower)`, so the barrier sits at the
//!   limits. The paper's term has no `1 / gamma_i^2`; with it, near the middle H3 is the
//!   spring `k3 / (2 m) (q_i - mid_i)^2` whatever the joint's range or unit. Without it the
//!   push grows like `gamma_i` and a 0.3 m prismatic joint (gamma 10 /m) at 80 % of its
//!   half-range asked for ~170 m/s^2 of self-motion: the platform flipped in 35 ms.
//!
//! `m` is the number of terms of each sum (the paper's `n`), so that gains do not scale
//! with the number of joints.

use skyarm_spec::Model;
use skyarm_spec::linalg::{Mat3, Vec3};
use skyarm_spec::reference::{base_rotation, euler_rate_matrix};

/// An obstacle: a sphere (a point when `radius` is 0).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Obstacle {
    pub center: [f64; 3],
    pub radius: f64,
}

/// H1 settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LevelPlatform {
    pub gain: f64,
    /// `k_phi_theta`, rad.
    pub max_tilt: f64,
}

/// H2 settings.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObstacleAvoidance {
    pub gain: f64,
    /// `d_0`, m.
    pub activation_distance: f64,
    /// Virtual cylinder around the platform, m.
    pub cylinder_radius: f64,
    pub cylinder_half_height: f64,
    /// `d_min`, m: clearance below which the virtual force stays at `k2 (1/d_min - 1/d_0)`.
    pub closest_distance: f64,
    /// Weight of the attitude part of `grad H2` (1: the plain gradient). Pushing the
    /// platform's rim away by tilting fights H1 and the rotor bounds; a small weight leaves
    /// the dodge to the base position, which the arm absorbs.
    pub attitude_weight: f64,
    pub obstacles: Vec<Obstacle>,
}

/// H3 settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointLimits {
    pub gain: f64,
}

/// The objectives in use (each optional) and the self-motion damping `K_N`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Redundancy {
    pub level: Option<LevelPlatform>,
    pub obstacles: Option<ObstacleAvoidance>,
    pub joint_limits: Option<JointLimits>,
    /// `K_N` (1/s). Self-motions the task does not see (the base rotating while the arm
    /// turns back under it) have little inertia, and a body lighter than the model raises
    /// their loop gain by the inverse of that fraction: 16 leaves room for a base at 5 % of
    /// its modelled inertia (with the rotor lead). Less lets self-motion drift (8: 25 of 100
    /// unstable at k = 10, mostly plants heavier than the model); more resists a constant
    /// moment better (25: the misplaced-rotor study's k = 3 has 4 instead of 20 of 100
    /// unstable) but over seven seeds of the default k = 10 gives 5 instead of 1 of 700.
    pub null_damping: f64,
}

impl Redundancy {
    /// The defaults for `model`: all three objectives, a cylinder 0.12 m beyond the rotors.
    pub fn for_model(model: &Model) -> Redundancy {
        let reach = model.rotors.iter().map(|r| (r.position.0[0].powi(2) + r.position.0[1].powi(2)).sqrt()).fold(0.0, f64::max);
        Redundancy {
            level: Some(LevelPlatform { gain: 60.0, max_tilt: 0.6 }),
            obstacles: Some(ObstacleAvoidance {
                gain: 6.0,
                activation_distance: 1.0,
                cylinder_radius: reach + 0.12,
                cylinder_half_height: 0.05,
                closest_distance: 0.03,
                attitude_weight: 0.3,
                obstacles: Vec::new(),
            }),
            joint_limits: Some(JointLimits { gain: 1.0 }),
            null_damping: 16.0,
        }
    }
}

/// What the objectives found at this state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Objectives {
    /// Smallest clearance between the platform cylinder and any obstacle (m); +inf without obstacles.
    pub clearance: f64,
    /// A barrier (H1 or H3) was evaluated at or past its bound and saturated.
    pub barrier_saturated: bool,
}

/// `d/dx tan^2(gamma x) = 2 gamma tan sec^2`, saturated just before the pole so that a state
/// past the barrier gives a large finite push back rather than an infinity.
fn tan_squared_gradient(gamma: f64, x: f64, saturated: &mut bool) -> f64 {
    let limit = 0.98 * std::f64::consts::FRAC_PI_2;
    let a = gamma * x;
    let a = if a.abs() > limit {
        *saturated = true;
        limit.copysign(a)
    } else {
        a
    };
    let (t, c) = (a.tan(), a.cos());
    2.0 * gamma * t / (c * c)
}

/// Signed distance from a point (in R) to the cylinder `|xy| <= r, |z| <= h`, and its
/// gradient with respect to the point.
fn cylinder_distance(p: Vec3<f64>, r: f64, h: f64) -> (f64, Vec3<f64>) {
    let [x, y, z] = p.0;
    let rho = (x * x + y * y).sqrt();
    let radial = if rho > 1e-12 { Vec3::new(x / rho, y / rho, 0.0) } else { Vec3::new(1.0, 0.0, 0.0) };
    let axial = Vec3::new(0.0, 0.0, if z >= 0.0 { 1.0 } else { -1.0 });
    let (er, ez) = (rho - r, z.abs() - h);
    match (er > 0.0, ez > 0.0) {
        (true, true) => {
            let d = (er * er + ez * ez).sqrt();
            (d, radial.scale(er / d) + axial.scale(ez / d))
        }
        (true, false) => (er, radial),
        (false, true) => (ez, axial),
        (false, false) => {
            if er > ez {
                (er, radial)
            } else {
                (ez, axial)
            }
        }
    }
}

/// The smallest clearance between the platform's virtual cylinder at `q` and `obstacles`
/// (negative when they overlap); +inf without obstacles.
pub fn clearance(q: &[f64], cylinder_radius: f64, cylinder_half_height: f64, obstacles: &[Obstacle]) -> f64 {
    let rot = base_rotation([q[3], q[4], q[5]]);
    let base = Vec3::new(q[0], q[1], q[2]);
    obstacles
        .iter()
        .map(|o| cylinder_distance(rot.tr_mul_vec(Vec3(o.center) - base), cylinder_radius, cylinder_half_height).0 - o.radius)
        .fold(f64::INFINITY, f64::min)
}

impl Redundancy {
    /// `grad (H1 + H2 + H3)` at `q`, written into `grad` (length nq).
    pub fn gradient(&self, model: &Model, q: &[f64], grad: &mut [f64]) -> Objectives {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let mut out = Objectives { clearance: f64::INFINITY, barrier_saturated: false };
        if let Some(h1) = &self.level {
            let gamma = std::f64::consts::PI / (2.0 * h1.max_tilt);
            for k in [3, 4] {
                grad[k] += h1.gain / 4.0 * tan_squared_gradient(gamma, q[k], &mut out.barrier_saturated);
            }
        }
        if let Some(h3) = &self.joint_limits {
            let limited: Vec<(usize, [f64; 2])> = model.joints.iter().enumerate().filter_map(|(i, j)| j.limits.map(|l| (i, l))).collect();
            let m = limited.len().max(1) as f64;
            for (i, [lo, hi]) in limited {
                let gamma = std::f64::consts::PI / (hi - lo);
                let x = q[6 + i] - 0.5 * (lo + hi);
                grad[6 + i] += h3.gain / (2.0 * m * gamma * gamma) * tan_squared_gradient(gamma, x, &mut out.barrier_saturated);
            }
        }
        if let Some(h2) = &self.obstacles {
            self.obstacle_gradient(h2, q, grad, &mut out);
        }
        out
    }

    fn obstacle_gradient(&self, h2: &ObstacleAvoidance, q: &[f64], grad: &mut [f64], out: &mut Objectives) {
        let eta = [q[3], q[4], q[5]];
        let (rot, rates): (Mat3<f64>, Mat3<f64>) = (base_rotation(eta), euler_rate_matrix(eta));
        let base = Vec3::new(q[0], q[1], q[2]);
        for o in &h2.obstacles {
            let v = Vec3(o.center) - base;
            let (surface, normal) = cylinder_distance(rot.tr_mul_vec(v), h2.cylinder_radius, h2.cylinder_half_height);
            let d = surface - o.radius;
            out.clearance = out.clearance.min(d);
            if d >= h2.activation_distance {
                continue;
            }
            let d_eff = d.max(h2.closest_distance);
            let dh_dd = -h2.gain * (1.0 / d_eff - 1.0 / h2.activation_distance);
            let n_world = rot.mul_vec(normal);
            // d depends on the point o_R = R_r^T (o - p): dd/dp = -R_r n, dd/domega = (R_r n) x v.
            let d_position = -n_world;
            let d_eta = rates.tr_mul_vec(n_world.cross(v));
            for k in 0..3 {
                grad[k] += dh_dd * d_position.0[k];
                grad[3 + k] += h2.attitude_weight * dh_dd * d_eta.0[k];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skyarm_spec::sample::{Rng, random_spec_text};

    /// The same objectives as a cost, for checking the analytic gradient.
    fn cost(r: &Redundancy, model: &Model, q: &[f64]) -> f64 {
        let mut h = 0.0;
        if let Some(h1) = &r.level {
            let gamma = std::f64::consts::PI / (2.0 * h1.max_tilt);
            h += h1.gain / 4.0 * ((gamma * q[3]).tan().powi(2) + (gamma * q[4]).tan().powi(2));
        }
        if let Some(h3) = &r.joint_limits {
            let limited: Vec<_> = model.joints.iter().enumerate().filter_map(|(i, j)| j.limits.map(|l| (i, l))).collect();
            let m = limited.len().max(1) as f64;
            for (i, [lo, hi]) in limited {
                let gamma = std::f64::consts::PI / (hi - lo);
                h += h3.gain / (2.0 * m * gamma * gamma) * (gamma * (q[6 + i] - 0.5 * (lo + hi))).tan().powi(2);
            }
        }
        if let Some(h2) = &r.obstacles {
            let eta = [q[3], q[4], q[5]];
            for o in &h2.obstacles {
                let v = Vec3(o.center) - Vec3::new(q[0], q[1], q[2]);
                let d = cylinder_distance(base_rotation(eta).tr_mul_vec(v), h2.cylinder_radius, h2.cylinder_half_height).0 - o.radius;
                let d0 = h2.activation_distance;
                if d < d0 {
                    h += h2.gain * ((d0 / d).ln() + d / d0 - 1.0);
                }
            }
        }
        h
    }

    #[test]
    fn gradients_match_central_differences() {
        let mut rng = Rng::new(5);
        let model = skyarm_spec::parse_str(&random_spec_text(&mut rng, "r", 3), "r").unwrap();
        let mut r = Redundancy::for_model(&model);
        if let Some(h2) = r.obstacles.as_mut() {
            h2.attitude_weight = 1.0; // the plain gradient of H2
        }
        for case in 0..40 {
            let q: Vec<f64> = (0..model.nq())
                .map(|k| match k {
                    0..3 => rng.range(-0.2, 0.2),
                    3..5 => rng.range(-0.4, 0.4),
                    5 => rng.range(-3.0, 3.0),
                    _ => rng.range(-0.5, 0.5),
                })
                .collect();
            // An obstacle 0.05-0.25 m from the cylinder: above, beside, or off its rim.
            let (rc, hc) = r.obstacles.as_ref().map(|h2| (h2.cylinder_radius, h2.cylinder_half_height)).unwrap_or_default();
            let gap = rng.range(0.05, 0.25);
            let local = match case % 3 {
                0 => Vec3::new(0.1, -0.1, hc + 0.02 + gap),
                1 => Vec3::new(rc + 0.02 + gap, 0.1, 0.0),
                _ => Vec3::new(rc + 0.02 + 0.7 * gap, 0.0, -(hc + 0.02 + 0.7 * gap)),
            };
            let center = Vec3::new(q[0], q[1], q[2]) + base_rotation([q[3], q[4], q[5]]).mul_vec(local);
            if let Some(h2) = r.obstacles.as_mut() {
                h2.obstacles = vec![Obstacle { center: center.0, radius: 0.02 }];
            }
            let mut grad = vec![0.0; model.nq()];
            r.gradient(&model, &q, &mut grad);
            for k in 0..model.nq() {
                let h = 1e-6;
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += h;
                qm[k] -= h;
                let fd = (cost(&r, &model, &qp) - cost(&r, &model, &qm)) / (2.0 * h);
                // Central differences: error ~h^2 f''' plus eps f / h, ~1e-8 here.
                assert!((fd - grad[k]).abs() <= 1e-6 * (1.0 + fd.abs()), "case {case} dH/dq{k}: analytic {} vs {fd}", grad[k]);
            }
        }
    }
}
