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
//!   half-range asked for ~170 m/s^2 of self-motion: the platform flipped in 35 ms. Its
//!   stiffness is bounded by `K_N^2 / 4`, where the self-motion damping is critical: past that
//!   point the barrier continues as the spring of that stiffness (value, slope and stiffness
//!   continuous), since a joint driven deep into `tan^2` meets a stiffness no delayed loop
//!   follows (`JointLimits::bounded`).
//!
//! - H4 (not in the paper), a posture: `k4 / 2 sum_arm (q_i - q_i^0)^2` about the arm's
//!   posture at the first step. H1 and H3 leave the arm's self-motion (the base translating
//!   while the arm turns back under it, the end effector still) with damping `K_N` but
//!   almost no stiffness: a constant moment the observer has not yet learnt (a centre of mass
//!   off the frame) throws the arm 0.24 rad within a second (8 mm on tilthex_arm4), and it
//!   takes minutes to return; the displaced posture spreads the rotors towards their bounds
//!   (docs/simulation.md, "Margins"). H4 is applied by the law (`Posture`), which keeps
//!   `q^0`.
//!
//! `m` is the number of terms of each sum (the paper's `n`), so that gains do not scale
//! with the number of joints.

use skyarm_model::{Parameters, Real};

use crate::geometry::{Vec3, base_rotation, cross, euler_rate_matrix, mul_vec, sub, tr_mul_vec};

/// An obstacle: a sphere (a point when `radius` is 0), in W.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Obstacle {
    pub center: [f64; 3],
    pub radius: f64,
}

/// How many obstacles H2 holds (fixed, so that the controller owns its memory).
pub const MAX_OBSTACLES: usize = 8;

/// Up to [`MAX_OBSTACLES`] obstacles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Obstacles {
    list: [Obstacle; MAX_OBSTACLES],
    len: usize,
}

/// [`Obstacles::push`] on a full list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Full;

impl Obstacles {
    pub fn push(&mut self, o: Obstacle) -> Result<(), Full> {
        let slot = self.list.get_mut(self.len).ok_or(Full)?;
        *slot = o;
        self.len += 1;
        Ok(())
    }
    pub fn clear(&mut self) {
        self.len = 0;
    }
    pub fn as_slice(&self) -> &[Obstacle] {
        &self.list[..self.len]
    }
    /// The first [`MAX_OBSTACLES`] of `list`, or [`Full`] when there are more.
    pub fn from_slice(list: &[Obstacle]) -> Result<Obstacles, Full> {
        let mut out = Obstacles::default();
        list.iter().try_for_each(|o| out.push(*o))?;
        Ok(out)
    }
}

/// H1 settings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LevelPlatform {
    pub gain: f64,
    /// `k_phi_theta`, rad.
    pub max_tilt: f64,
}

impl LevelPlatform {
    /// H1 whose stiffness at level is `K_N^2 / 4`, so that the attitude's self-motion is
    /// critically damped by `K_N` (`null_damping`): near level eq. (18)'s gradient is
    /// `(k1 / 4) 2 gamma tan(gamma x) sec^2(gamma x) ~ (k1 gamma^2 / 2) x`, `gamma = pi / (2 k_phi_theta)`.
    pub fn critically_damped(null_damping: f64, max_tilt: f64) -> LevelPlatform {
        let gamma = core::f64::consts::PI / (2.0 * max_tilt);
        LevelPlatform { gain: null_damping * null_damping / (2.0 * gamma * gamma), max_tilt }
    }
}

/// H2 settings.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    pub obstacles: Obstacles,
}

/// H3 settings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointLimits {
    pub gain: f64,
    /// Each term divided by `gamma_i^2` (a spring of the same stiffness near the middle of
    /// any range, see the module's text); `false` is the paper's eq. (20) as written.
    pub normalized: bool,
    /// The barrier's stiffness bounded by `K_N^2 / 4` (where the self-motion damping is
    /// critical): past that point the push grows as a spring of that stiffness, not as
    /// `tan^2`. A joint driven deep into the barrier otherwise meets a stiffness the delayed,
    /// lagged loop cannot follow (a 0.3 m prismatic joint near its limit). `false`: the
    /// barrier as eq. (20) has it, saturated only at 98 % of the range.
    pub bounded: bool,
}

/// H4 settings: the stiffness `k4` (1/s^2) of the arm's posture about the first step's.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Posture {
    pub gain: f64,
}

/// `grad H4 = k4 (q - q^0)` on the arm's coordinates (from 6 on), added into `grad`.
pub fn posture_gradient<T: Real, const NQ: usize>(gain: T, rest: &[T; NQ], q: &[T; NQ], grad: &mut [T; NQ]) {
    for i in 6..NQ {
        grad[i] += gain * (q[i] - rest[i]);
    }
}

/// The objectives in use (each optional) and the self-motion damping `K_N`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Redundancy {
    pub level: Option<LevelPlatform>,
    pub obstacles: Option<ObstacleAvoidance>,
    pub joint_limits: Option<JointLimits>,
    pub posture: Option<Posture>,
    /// `K_N` (1/s). Self-motions the task does not see (the base rotating while the arm
    /// turns back under it) have little inertia, and a body lighter than the model raises
    /// their loop gain by the inverse of that fraction; a lighter damping leaves room for
    /// that, a stiffer one resists a constant moment better (docs/simulation.md).
    pub null_damping: f64,
}

impl Redundancy {
    /// The defaults for a model: all three objectives, a cylinder 0.12 m beyond the rotors.
    pub fn for_model<const NQ: usize, const NU: usize>(parameters: &Parameters<NQ, NU>) -> Redundancy {
        Redundancy {
            level: Some(LevelPlatform { gain: 60.0, max_tilt: 0.6 }),
            obstacles: Some(ObstacleAvoidance {
                gain: 6.0,
                activation_distance: 1.0,
                cylinder_radius: parameters.rotor_reach() + 0.12,
                cylinder_half_height: 0.05,
                closest_distance: 0.03,
                attitude_weight: 0.3,
                obstacles: Obstacles::default(),
            }),
            joint_limits: Some(JointLimits { gain: 1.0, normalized: true, bounded: true }),
            posture: None,
            null_damping: 16.0,
        }
    }
}

/// What the objectives found at this state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Objectives<T> {
    /// Smallest clearance between the platform cylinder and any obstacle (m); +inf without obstacles.
    pub clearance: T,
    /// A barrier (H1 or H3) was evaluated at or past its bound and saturated.
    pub barrier_saturated: bool,
}

/// `d/dx tan^2(gamma x) = 2 gamma tan sec^2`, saturated just before the pole so that a state
/// past the barrier gives a large finite push back rather than an infinity.
fn tan_squared_gradient<T: Real>(gamma: T, x: T, saturated: &mut bool) -> T {
    let limit = T::from_f64(0.98 * core::f64::consts::FRAC_PI_2);
    let a = gamma * x;
    let a = if a.abs() > limit {
        *saturated = true;
        limit.copysign(a)
    } else {
        a
    };
    let (t, c) = (a.tan(), a.cos());
    T::from_f64(2.0) * gamma * t / (c * c)
}

/// Signed distance from a point (in R) to the cylinder `|xy| <= r, |z| <= h`, and its
/// gradient with respect to the point.
fn cylinder_distance<T: Real>(p: Vec3<T>, r: T, h: T) -> (T, Vec3<T>) {
    let [x, y, z] = p;
    let rho = (x * x + y * y).sqrt();
    let radial = if rho > T::from_f64(1e-12) { [x / rho, y / rho, T::ZERO] } else { [T::ONE, T::ZERO, T::ZERO] };
    let axial = [T::ZERO, T::ZERO, if z >= T::ZERO { T::ONE } else { -T::ONE }];
    let (er, ez) = (rho - r, z.abs() - h);
    match (er > T::ZERO, ez > T::ZERO) {
        (true, true) => {
            let d = (er * er + ez * ez).sqrt();
            (d, [0, 1, 2].map(|k| radial[k] * (er / d) + axial[k] * (ez / d)))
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

fn vec3<T: Real>(x: [f64; 3]) -> Vec3<T> {
    x.map(T::from_f64)
}

/// The smallest clearance between the platform's virtual cylinder at `q` (base position and
/// attitude, `q[0..6]`) and `obstacles` (negative when they overlap); +inf without obstacles.
pub fn clearance<T: Real>(q: &[T], cylinder_radius: f64, cylinder_half_height: f64, obstacles: &[Obstacle]) -> T {
    let rot = base_rotation([q[3], q[4], q[5]]);
    let base = [q[0], q[1], q[2]];
    let (r, h) = (T::from_f64(cylinder_radius), T::from_f64(cylinder_half_height));
    obstacles
        .iter()
        .map(|o| cylinder_distance(tr_mul_vec(&rot, sub(vec3(o.center), base)), r, h).0 - T::from_f64(o.radius))
        .fold(T::INFINITY, T::min)
}

/// The objectives with every coefficient computed once in the law's precision (a Cortex-M4F
/// has no double-precision unit: nothing of the settings' f64 arithmetic runs per step).
#[derive(Clone, Copy, Debug)]
pub struct Prepared<T, const NQ: usize> {
    /// H1: `k1 / 4` and `gamma`.
    level: Option<(T, T)>,
    /// H3 per coordinate: `k3 / (2 m gamma^2)`, `gamma`, the middle of the range.
    limits: [Option<Barrier<T>>; NQ],
    avoid: Option<Avoid<T>>,
    pub null_damping: T,
}

/// H3 for one joint: `gain * tan^2(gamma (q - mid))` up to `edge` (from `mid`), where its
/// stiffness reaches the bound, and beyond it the spring of that stiffness (same value and
/// slope at `edge`): `push(edge) + stiffness (|q - mid| - edge)`.
#[derive(Clone, Copy, Debug)]
struct Barrier<T> {
    gain: T,
    gamma: T,
    mid: T,
    edge: T,
    push: T,
    stiffness: T,
    /// `|q - mid|` where the unbounded barrier saturates (98 % of the half range), for the
    /// report's `barrier_saturated`.
    saturation: T,
}

/// The H3 barrier of `gain tan^2(gamma x)` (its gradient `2 gain gamma tan sec^2`, stiffness
/// `2 gain gamma^2 sec^2 (sec^2 + 2 tan^2) = 2 gain gamma^2 (3 s^2 - 2 s)`, `s = sec^2`)
/// whose stiffness stops growing at `bound`: `s* = (1 + sqrt(1 + 3 c)) / 3`,
/// `c = bound / (2 gain gamma^2)`.
fn barrier<T: Real>(gain: f64, gamma: f64, mid: f64, bound: f64) -> Barrier<T> {
    // In `s = sec^2` alone (tan^2 = s - 1), so that only `atan` runs: a firmware then links
    // no double-precision `cos` or `tan` with their argument reduction (settings time only).
    let c = bound / (2.0 * gain * gamma * gamma);
    let s = ((1.0 + libm::sqrt(1.0 + 3.0 * c)) / 3.0).clamp(1.0, 1.0 + SATURATION_TAN * SATURATION_TAN);
    let t = libm::sqrt(s - 1.0);
    let push = 2.0 * gain * gamma * t * s;
    // Unbounded: past 98 % the push stays as it is there (as `tan_squared_gradient` clamps).
    let stiffness = if bound.is_finite() { 2.0 * gain * gamma * gamma * s * (s + 2.0 * t * t) } else { 0.0 };
    Barrier {
        gain: T::from_f64(gain),
        gamma: T::from_f64(gamma),
        mid: T::from_f64(mid),
        edge: T::from_f64(libm::atan(t) / gamma),
        push: T::from_f64(push),
        stiffness: T::from_f64(stiffness),
        saturation: T::from_f64(0.98 * core::f64::consts::FRAC_PI_2 / gamma),
    }
}

/// `tan(0.98 pi / 2)`, where `tan_squared_gradient` saturates (a test checks it against libm).
const SATURATION_TAN: f64 = 31.820515953773853;

impl<T: Real> Barrier<T> {
    fn gradient(&self, q: T, saturated: &mut bool) -> T {
        let x = q - self.mid;
        if x.abs() <= self.edge {
            return self.gain * tan_squared_gradient(self.gamma, x, saturated);
        }
        if x.abs() >= self.saturation {
            *saturated = true;
        }
        (self.push + self.stiffness * (x.abs() - self.edge)).copysign(x)
    }
}

#[derive(Clone, Copy, Debug)]
struct Avoid<T> {
    gain: T,
    activation: T,
    inverse_activation: T,
    radius: T,
    half_height: T,
    closest: T,
    attitude_weight: T,
    centers: [Vec3<T>; MAX_OBSTACLES],
    radii: [T; MAX_OBSTACLES],
    len: usize,
}

impl Redundancy {
    /// These objectives for a model with per-coordinate `limits` (docs/spec.md), in `T`.
    pub fn prepare<T: Real, const NQ: usize>(&self, limits: &[Option<[f64; 2]>; NQ]) -> Prepared<T, NQ> {
        let level = self.level.map(|h1| (T::from_f64(h1.gain / 4.0), T::from_f64(core::f64::consts::PI / (2.0 * h1.max_tilt))));
        let mut prepared_limits = [None; NQ];
        if let Some(h3) = &self.joint_limits {
            let m = limits.iter().filter(|l| l.is_some()).count().max(1) as f64;
            for (out, limit) in prepared_limits.iter_mut().zip(limits) {
                *out = limit.map(|[lo, hi]| {
                    let gamma = core::f64::consts::PI / (hi - lo);
                    let shape = if h3.normalized { gamma * gamma } else { 1.0 };
                    let bound = if h3.bounded { 0.25 * self.null_damping * self.null_damping } else { f64::INFINITY };
                    barrier(h3.gain / (2.0 * m * shape), gamma, 0.5 * (lo + hi), bound)
                });
            }
        }
        let avoid = self.obstacles.as_ref().map(|h2| {
            let list = h2.obstacles.as_slice();
            Avoid {
                gain: T::from_f64(h2.gain),
                activation: T::from_f64(h2.activation_distance),
                inverse_activation: T::from_f64(1.0 / h2.activation_distance),
                radius: T::from_f64(h2.cylinder_radius),
                half_height: T::from_f64(h2.cylinder_half_height),
                closest: T::from_f64(h2.closest_distance),
                attitude_weight: T::from_f64(h2.attitude_weight),
                centers: core::array::from_fn(|i| list.get(i).map_or([T::ZERO; 3], |o| vec3(o.center))),
                radii: core::array::from_fn(|i| list.get(i).map_or(T::ZERO, |o| T::from_f64(o.radius))),
                len: list.len(),
            }
        });
        Prepared { level, limits: prepared_limits, avoid, null_damping: T::from_f64(self.null_damping) }
    }

    /// `grad (H1 + H2 + H3)` at `q`, written into `grad` (preparing on every call: for tests
    /// and one-off use; the controller prepares once).
    pub fn gradient<T: Real, const NQ: usize>(&self, limits: &[Option<[f64; 2]>; NQ], q: &[T; NQ], grad: &mut [T; NQ]) -> Objectives<T> {
        self.prepare(limits).gradient(q, grad)
    }
}

impl<T: Real, const NQ: usize> Prepared<T, NQ> {
    /// `grad (H1 + H2 + H3)` at `q`, written into `grad`.
    pub fn gradient(&self, q: &[T; NQ], grad: &mut [T; NQ]) -> Objectives<T> {
        grad.iter_mut().for_each(|g| *g = T::ZERO);
        let mut out = Objectives { clearance: T::INFINITY, barrier_saturated: false };
        if let Some((gain, gamma)) = self.level {
            for k in [3, 4] {
                grad[k] += gain * tan_squared_gradient(gamma, q[k], &mut out.barrier_saturated);
            }
        }
        for (k, limit) in self.limits.iter().enumerate() {
            if let Some(h3) = limit {
                grad[k] += h3.gradient(q[k], &mut out.barrier_saturated);
            }
        }
        if let Some(h2) = &self.avoid {
            obstacle_gradient(h2, q, grad, &mut out);
        }
        out
    }
}

fn obstacle_gradient<T: Real, const NQ: usize>(h2: &Avoid<T>, q: &[T; NQ], grad: &mut [T; NQ], out: &mut Objectives<T>) {
    let eta = [q[3], q[4], q[5]];
    let (rot, rates) = (base_rotation(eta), euler_rate_matrix(eta));
    let base = [q[0], q[1], q[2]];
    for (center, radius) in h2.centers.iter().zip(&h2.radii).take(h2.len) {
        let v = sub(*center, base);
        let (surface, normal) = cylinder_distance(tr_mul_vec(&rot, v), h2.radius, h2.half_height);
        let d = surface - *radius;
        out.clearance = out.clearance.min(d);
        if d >= h2.activation {
            continue;
        }
        let d_eff = d.max(h2.closest);
        let dh_dd = -h2.gain * (T::ONE / d_eff - h2.inverse_activation);
        let n_world = mul_vec(&rot, normal);
        // d depends on the point o_R = R_r^T (o - p): dd/dp = -R_r n, dd/domega = (R_r n) x v.
        let d_eta = tr_mul_vec(&rates, cross(n_world, v));
        for k in 0..3 {
            grad[k] -= dh_dd * n_world[k];
            grad[3 + k] += h2.attitude_weight * dh_dd * d_eta[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NQ: usize = 9;

    struct Lcg(u64);
    impl Lcg {
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    /// The same objectives as a cost, for checking the analytic gradient.
    fn cost(r: &Redundancy, limits: &[Option<[f64; 2]>; NQ], q: &[f64; NQ]) -> f64 {
        let mut h = 0.0;
        if let Some(h1) = &r.level {
            let gamma = core::f64::consts::PI / (2.0 * h1.max_tilt);
            h += h1.gain / 4.0 * (libm::tan(gamma * q[3]).powi(2) + libm::tan(gamma * q[4]).powi(2));
        }
        if let Some(h3) = &r.joint_limits {
            let m = limits.iter().filter(|l| l.is_some()).count().max(1) as f64;
            for (k, l) in limits.iter().enumerate() {
                let Some([lo, hi]) = *l else { continue };
                let gamma = core::f64::consts::PI / (hi - lo);
                let shape = if h3.normalized { gamma * gamma } else { 1.0 };
                let gain = h3.gain / (2.0 * m * shape);
                let bound = if h3.bounded { 0.25 * r.null_damping * r.null_damping } else { f64::INFINITY };
                let b: Barrier<f64> = barrier(gain, gamma, 0.5 * (lo + hi), bound);
                let x = (q[k] - 0.5 * (lo + hi)).abs();
                // Past the edge: the value there, the push there times the distance, and the
                // spring of the bounded stiffness.
                let beyond = (x - b.edge).max(0.0);
                h += gain * libm::tan(gamma * x.min(b.edge)).powi(2) + b.push * beyond + 0.5 * b.stiffness * beyond * beyond;
            }
        }
        if let Some(h2) = &r.obstacles {
            let eta = [q[3], q[4], q[5]];
            for o in h2.obstacles.as_slice() {
                let v = sub(o.center, [q[0], q[1], q[2]]);
                let d = cylinder_distance(tr_mul_vec(&base_rotation(eta), v), h2.cylinder_radius, h2.cylinder_half_height).0 - o.radius;
                let d0 = h2.activation_distance;
                if d < d0 {
                    h += h2.gain * (libm::log(d0 / d) + d / d0 - 1.0);
                }
            }
        }
        h
    }

    #[test]
    fn gradients_match_central_differences() {
        let mut rng = Lcg(5);
        // A revolute joint with limits, one without, a short prismatic one.
        let mut limits = [None; NQ];
        limits[6] = Some([-2.0, 1.5]);
        limits[8] = Some([0.05, 0.35]);
        let mut rotors = [[0.0; 3]; 6];
        for (i, p) in rotors.iter_mut().enumerate() {
            let a = i as f64 * core::f64::consts::FRAC_PI_3;
            *p = [0.4 * libm::cos(a), 0.4 * libm::sin(a), 0.0];
        }
        let parameters = Parameters::<NQ, 6> {
            gravity: [0.0, 0.0, -9.81],
            base_mass: 2.0,
            base_com: [0.0; 3],
            total_mass: 3.0,
            damping: [0.0; NQ],
            limits,
            k_f: 1e-5,
            k_d: 1e-7,
            u_min: 0.0,
            u_max: 1e6,
            rotor_positions: rotors,
            rotor_axes: [[0.0, 0.0, 1.0]; 6],
            rotor_spins: [1.0, -1.0, 1.0, -1.0, 1.0, -1.0],
        };
        let mut r = Redundancy::for_model(&parameters);
        if let Some(h2) = r.obstacles.as_mut() {
            h2.attitude_weight = 1.0; // the plain gradient of H2
        }
        for case in 0..40 {
            let q: [f64; NQ] = core::array::from_fn(|k| match k {
                0..3 => rng.range(-0.2, 0.2),
                3..5 => rng.range(-0.4, 0.4),
                5 => rng.range(-3.0, 3.0),
                // Past the bounded barrier's edge (0.11 from the middle) on either side.
                8 => rng.range(0.06, 0.34),
                _ => rng.range(-0.5, 0.5),
            });
            // An obstacle 0.05-0.25 m from the cylinder: above, beside, or off its rim.
            let (rc, hc) = r.obstacles.as_ref().map(|h2| (h2.cylinder_radius, h2.cylinder_half_height)).unwrap_or_default();
            let gap = rng.range(0.05, 0.25);
            let local = match case % 3 {
                0 => [0.1, -0.1, hc + 0.02 + gap],
                1 => [rc + 0.02 + gap, 0.1, 0.0],
                _ => [rc + 0.02 + 0.7 * gap, 0.0, -(hc + 0.02 + 0.7 * gap)],
            };
            let offset = mul_vec(&base_rotation([q[3], q[4], q[5]]), local);
            let center = [q[0] + offset[0], q[1] + offset[1], q[2] + offset[2]];
            if let Some(h2) = r.obstacles.as_mut() {
                h2.obstacles = Obstacles::from_slice(&[Obstacle { center, radius: 0.02 }]).unwrap();
            }
            // H3 in both shapes, the paper's and the normalized one, bounded and not.
            if let Some(h3) = r.joint_limits.as_mut() {
                h3.normalized = case % 2 == 0;
                h3.bounded = case % 4 < 2;
            }
            let mut grad = [0.0; NQ];
            r.gradient(&limits, &q, &mut grad);
            for k in 0..NQ {
                let h = 1e-6;
                let (mut qp, mut qm) = (q, q);
                qp[k] += h;
                qm[k] -= h;
                let fd = (cost(&r, &limits, &qp) - cost(&r, &limits, &qm)) / (2.0 * h);
                // Central differences: error ~h^2 f''' plus eps f / h, ~1e-8 here.
                assert!((fd - grad[k]).abs() <= 1e-6 * (1.0 + fd.abs()), "case {case} dH/dq{k}: analytic {} vs {fd}", grad[k]);
            }
        }
    }

    #[test]
    fn the_saturation_constant_is_tan_at_98_percent() {
        let t = libm::tan(0.98 * core::f64::consts::FRAC_PI_2);
        assert!((SATURATION_TAN - t).abs() <= 4.0 * f64::EPSILON * t, "{t:.17}");
    }

    #[test]
    fn the_obstacle_list_is_bounded() {
        let mut list = Obstacles::default();
        for _ in 0..MAX_OBSTACLES {
            list.push(Obstacle::default()).unwrap();
        }
        assert_eq!(list.push(Obstacle::default()), Err(Full));
        assert_eq!(list.as_slice().len(), MAX_OBSTACLES);
    }
}
