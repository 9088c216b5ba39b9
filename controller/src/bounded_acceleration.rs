//! The joint acceleration nearest to the one eq. (11) asks that the rotors can give. Eq. (8)
//! is affine in the acceleration with slope `M`, so with `d = qdd - u_q` the inputs are
//! `u(d) = u_0 + B d`, `B = G^# M_b` (`M_b` the base's six rows of `M`, `G^#` the
//! allocation's minimum-norm inverse, `u_0` the inputs at `u_q`), and
//!
//! `min_d 1/2 d^T H d`   s.t.   `u_min - u_0 <= B d <= u_max - u_0`,
//! `H = w_a S^T S + w_e J^T J + w_r 1`
//!
//! (`S` the rows of the base's roll and pitch): what is given up first is the null-space
//! motion (`w_r` smallest), then the end effector's task, last the base's attitude. The arm's
//! accelerations are free variables, so the solution may turn the arm to push the base
//! (its reaction is in `M_b`) where the desaturation by axes (`desaturation.rs`) can only
//! scale the base's wrench and leave the arm's torques to follow.
//!
//! Solved in its dual: `d = -H^-1 B^T nu`, `nu` in R^nu minimising
//! `1/2 nu^T Q nu + sum_i max(h_i nu_i, l_i nu_i)`, `Q = B H^-1 B^T`, `l = u_min - u_0`,
//! `h = u_max - u_0` (`nu_i > 0`: input `i` on its upper bound, `< 0` its lower), by a
//! primal active set ([`active_set`]), exact when it stops. Where it cannot be solved (a
//! singular face, the iterations spent) `u_q` is left as it was and the allocation's
//! desaturation follows as before.

use skyarm_model::{Quantities, Real, cholesky};

use crate::allocation::MinimumNorm;
use crate::equations::row_dot;

/// The weights of `H`: relative, dimensionless (accelerations in the model's units).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BoundedAcceleration {
    /// `w_a`: the base's roll and pitch.
    pub attitude: f64,
    /// `w_e`: the end effector's six task accelerations.
    pub task: f64,
    /// `w_r`: every coordinate (the null-space motion, and `H`'s regularisation).
    pub rest: f64,
    /// The bounds held in from each side by this fraction of the input range: the room the
    /// rotor lead needs to speed a rotor up or down.
    pub margin: f64,
}

impl Default for BoundedAcceleration {
    fn default() -> Self {
        BoundedAcceleration { attitude: 100.0, task: 1.0, rest: 0.001, margin: 0.05 }
    }
}

/// `H`'s weights in the law's precision.
#[derive(Clone, Copy, Debug)]
pub struct BoundedCoefficients<T> {
    weights: [T; 3],
    margin: T,
}

impl<T: Real> BoundedCoefficients<T> {
    pub fn new(b: &BoundedAcceleration) -> Self {
        BoundedCoefficients { weights: [b.attitude, b.task, b.rest].map(T::from_f64), margin: T::from_f64(b.margin) }
    }
}

/// `uq` moved to the nearest acceleration (in `H`) whose inputs lie within `[low, high]`,
/// where the inputs `u0` at `uq` (the minimum-norm inputs of its wrench by `inverse`) leave
/// them; `true` when it moved.
pub fn bound_acceleration<T: Real, const NQ: usize, const NU: usize>(
    c: &BoundedCoefficients<T>,
    k: &Quantities<T, NQ, NU>,
    inverse: &MinimumNorm<'_, T, NU>,
    u0: &[T; NU],
    (low, high): (T, T),
    uq: &mut [T; NQ],
) -> bool {
    // No margin from a range without an upper bound (a spec may leave `u_max` out).
    let range = high - low;
    let room = if range.is_finite() { c.margin * range } else { T::ZERO };
    let (low, high) = (low + room, high - room);
    if u0.iter().all(|&u| u >= low && u <= high) {
        return false;
    }
    bound_infeasible(c, k, inverse, u0, (low, high), uq)
}

/// [`bound_acceleration`] where `u0` is outside the bounds (held in by the margin). Not
/// inlined: its buffers stay out of the frame of a step that is not saturated.
#[inline(never)]
fn bound_infeasible<T: Real, const NQ: usize, const NU: usize>(
    c: &BoundedCoefficients<T>,
    k: &Quantities<T, NQ, NU>,
    inverse: &MinimumNorm<'_, T, NU>,
    u0: &[T; NU],
    (low, high): (T, T),
    uq: &mut [T; NQ],
) -> bool {
    let b = input_map(inverse, k);
    let Some(h) = cholesky::factor(&weighted_metric(c, k)) else { return false };
    // X_i = H^-1 B_i^T, Q_ij = B_i X_j.
    let x: [[T; NQ]; NU] = cholesky::solve_each(&h, &b);
    let q: [[T; NU]; NU] = core::array::from_fn(|i| core::array::from_fn(|j| row_dot(&b[i], &x[j])));
    let bounds: [(T, T); NU] = core::array::from_fn(|i| (low - u0[i], high - u0[i]));
    let Some(nu) = active_set(&q, &bounds) else { return false };
    for (j, a) in uq.iter_mut().enumerate() {
        let mut s = T::ZERO;
        for i in 0..NU {
            s += nu[i] * x[i][j];
        }
        *a -= s;
    }
    true
}

/// `B = G^# M_b`, row `i` the change of input `i` per unit of each coordinate's acceleration.
fn input_map<T: Real, const NQ: usize, const NU: usize>(inverse: &MinimumNorm<'_, T, NU>, k: &Quantities<T, NQ, NU>) -> [[T; NQ]; NU] {
    let columns: [[T; 6]; NQ] = core::array::from_fn(|j| core::array::from_fn(|r| k.mass_matrix[r][j]));
    let y = cholesky::solve_each(&inverse.l, &columns);
    let mut b = [[T::ZERO; NQ]; NU];
    for j in 0..NQ {
        let column = inverse.times(&y[j]);
        for i in 0..NU {
            b[i][j] = column[i];
        }
    }
    b
}

/// `H = w_a S^T S + w_e J^T J + w_r 1`.
fn weighted_metric<T: Real, const NQ: usize, const NU: usize>(c: &BoundedCoefficients<T>, k: &Quantities<T, NQ, NU>) -> [[T; NQ]; NQ] {
    let [attitude, task, rest] = c.weights;
    let mut h = [[T::ZERO; NQ]; NQ];
    // The lower triangle, mirrored: `J_ri J_rj` and `J_rj J_ri` round alike.
    for i in 0..NQ {
        for j in 0..=i {
            let mut s = T::ZERO;
            for r in 0..6 {
                s += k.jacobian[r][i] * k.jacobian[r][j];
            }
            let diagonal = if i == j { rest + if i == 3 || i == 4 { attitude } else { T::ZERO } } else { T::ZERO };
            h[i][j] = task * s + diagonal;
            h[j][i] = h[i][j];
        }
    }
    h
}

/// Which side of 0 a multiplier is on: 0 fixed there, 1 positive (its input on the upper
/// bound), -1 negative (on the lower).
type Bound = i8;

/// The dual's minimiser `nu` by a primal active set (Nocedal and Wright, Algorithm 16.3,
/// with the kink of each `max(h_i nu_i, l_i nu_i)` at 0 in place of a bound): from `nu = 0`,
/// minimise over the free multipliers with each on its side of 0 (`Q_FF nu_F = -b_F`); a
/// multiplier that would cross 0 stops the step there and is fixed at 0; at a face's minimum,
/// free the fixed multiplier whose input leaves its interval the most (`-(Q nu)_i` beyond
/// `[l_i, h_i]`), and stop when none does. The dual objective falls at every step, so no set
/// repeats. `None` when a face's system is singular or the iterations run out.
fn active_set<T: Real, const NU: usize>(q: &[[T; NU]; NU], bounds: &[(T, T); NU]) -> Option<[T; NU]> {
    let mut nu = [T::ZERO; NU];
    let mut side: [Bound; NU] = [0; NU];
    for _ in 0..ITERATIONS {
        let target = solve_active(q, bounds, &side)?;
        // The longest step towards the face's minimum that keeps every free multiplier on its side.
        let mut step = T::ONE;
        let mut blocking = None;
        for i in (0..NU).filter(|&i| side[i] != 0) {
            let crosses = if side[i] > 0 { target[i] < T::ZERO } else { target[i] > T::ZERO };
            if crosses {
                let t = nu[i] / (nu[i] - target[i]);
                if t < step {
                    step = t;
                    blocking = Some(i);
                }
            }
        }
        for i in 0..NU {
            nu[i] += step * (target[i] - nu[i]);
        }
        if let Some(i) = blocking {
            nu[i] = T::ZERO;
            side[i] = 0;
            continue;
        }
        // At the face's minimum: the fixed multiplier whose input leaves its interval most.
        let mut worst = (T::ZERO, None);
        for i in (0..NU).filter(|&i| side[i] == 0) {
            let change = -row_dot(&q[i], &nu);
            let (l, h) = bounds[i];
            let (excess, s) = if change > h { (change - h, 1) } else { (l - change, -1) };
            if excess > worst.0 {
                worst = (excess, Some((i, s)));
            }
        }
        match worst.1 {
            Some((i, s)) => side[i] = s,
            None => return Some(nu),
        }
    }
    None
}

/// Enough for every input to enter and leave a few times (each face is entered once).
const ITERATIONS: usize = 64;

/// `Q_AA nu_A = -b_A`, `nu` zero off the active set. The factorisation and the solves run
/// over the active indices only: with the inactive rows and columns replaced by the
/// identity's, [`cholesky::factor`] and [`cholesky::solve`] would compute the same numbers
/// (the identity's entries contribute exact zeros) for `NU^3 / 6` operations where this
/// takes `|A|^3 / 6`.
fn solve_active<T: Real, const NU: usize>(q: &[[T; NU]; NU], bounds: &[(T, T); NU], active: &[Bound; NU]) -> Option<[T; NU]> {
    let mut index = [0usize; NU];
    let mut m = 0;
    for (i, side) in active.iter().enumerate() {
        if *side != 0 {
            index[m] = i;
            m += 1;
        }
    }
    let index = &index[..m];
    // L L^T = Q_AA, row by row of the active set (Golub and Van Loan, Alg. 4.2.1).
    let mut l = [[T::ZERO; NU]; NU];
    for (j, &aj) in index.iter().enumerate() {
        let mut d = q[aj][aj];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if !(d > T::ZERO) || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        l[j][j] = d;
        for (i, &ai) in index.iter().enumerate().skip(j + 1) {
            let mut s = q[ai][aj];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / d;
        }
    }
    let mut x = [T::ZERO; NU];
    for (i, &ai) in index.iter().enumerate() {
        let mut s = if active[ai] > 0 { -bounds[ai].1 } else { -bounds[ai].0 };
        for k in 0..i {
            s -= l[i][k] * x[k];
        }
        x[i] = s / l[i][i];
    }
    for i in (0..m).rev() {
        let mut s = x[i];
        for k in i + 1..m {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    let mut nu = [T::ZERO; NU];
    for (i, &ai) in index.iter().enumerate() {
        nu[ai] = x[i];
    }
    Some(nu)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::minimum_norm_inputs;
    use skyarm_generated::tilthex_arm4::{Model, NQ, NU};
    use skyarm_model::{Kernels, Robot};

    struct Lcg(u64);
    impl Lcg {
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    /// The model's kernels at a random state near the tilt envelope and a random ask: the
    /// hover's generalized forces plus up to `scale` of the weight in each force and of the
    /// weight's moment at 5 cm in each moment.
    fn random_case(rng: &mut Lcg, scale: f64) -> (Quantities<f64, NQ, NU>, [f64; NQ]) {
        let q: [f64; NQ] = core::array::from_fn(|i| match i {
            3 | 4 => rng.range(-0.3, 0.3),
            0..=2 => rng.range(-1.0, 1.0),
            _ => rng.range(-1.5, 1.5),
        });
        let qd: [f64; NQ] = core::array::from_fn(|_| rng.range(-1.0, 1.0));
        let mut k = Quantities::zeros();
        <Model as Kernels<f64, NQ, NU>>::evaluate_into(&q, &qd, &mut k);
        let m = Model::PARAMETERS.base_mass * 9.81;
        let tau = core::array::from_fn(|i| k.gravity[i] + scale * m * rng.range(-1.0, 1.0) * if (3..6).contains(&i) { 0.05 } else { 1.0 });
        (k, tau)
    }

    /// [`bound_acceleration`] as the law calls it: the inverse and the inputs at `uq` first.
    fn bound(c: &BoundedCoefficients<f64>, k: &Quantities<f64, NQ, NU>, tau: &[f64; NQ], bounds: (f64, f64), uq: &mut [f64; NQ]) -> bool {
        let inverse = MinimumNorm::new(&k.allocation).unwrap();
        let u0 = inverse.inputs(core::array::from_fn(|r| tau[r]));
        bound_acceleration(c, k, &inverse, &u0, bounds, uq)
    }

    fn inputs(k: &Quantities<f64, NQ, NU>, tau: &[f64; NQ]) -> [f64; NU] {
        let mut u = [0.0; NU];
        minimum_norm_inputs(k.allocation.as_flattened(), &core::array::from_fn(|r| tau[r]), &mut u).unwrap();
        u
    }

    /// One factorisation gives each column's inputs bit for bit as the allocation's
    /// `minimum_norm_inputs` does.
    #[test]
    fn the_minimum_norm_columns_are_the_allocations() {
        let mut rng = Lcg(13);
        for _ in 0..200 {
            let (k, tau) = random_case(&mut rng, 1.0);
            let inverse = MinimumNorm::new(&k.allocation).unwrap();
            assert_eq!(inverse.inputs(core::array::from_fn(|r| tau[r])).map(f64::to_bits), inputs(&k, &tau).map(f64::to_bits));
            let b = input_map(&inverse, &k);
            for j in 0..NQ {
                let column: [f64; NQ] = core::array::from_fn(|i| k.mass_matrix[i][j]);
                let expected = inputs(&k, &column);
                assert!((0..NU).all(|i| b[i][j].to_bits() == expected[i].to_bits()), "column {j}");
            }
        }
    }

    /// The dual's minimiser satisfies the primal's optimality conditions: with
    /// `d = -H^-1 B^T nu` the inputs `u_0 + B d` lie within the bounds, an input whose
    /// multiplier is positive (negative) sits on its upper (lower) bound, and the set settles
    /// on every case. Round-off: `B d = -Q nu` is a sum of products, so its error is a few
    /// ulps of `sum_j |Q_ij nu_j|` (1e-13 of it leaves room for the solve's).
    #[test]
    fn the_solution_is_feasible_and_optimal() {
        let mut rng = Lcg(7);
        let p = Model::PARAMETERS;
        let c = BoundedCoefficients::new(&BoundedAcceleration { margin: 0.0, ..BoundedAcceleration::default() });
        let (low, high) = (p.u_min, p.u_max);
        let mut saturated = 0;
        for _ in 0..2000 {
            let (k, tau) = random_case(&mut rng, 1.5);
            let u0 = inputs(&k, &tau);
            let b = input_map(&MinimumNorm::new(&k.allocation).unwrap(), &k);
            let h = cholesky::factor(&weighted_metric(&c, &k)).unwrap();
            let x: [[f64; NQ]; NU] = core::array::from_fn(|i| cholesky::solve(&h, b[i]));
            let q: [[f64; NU]; NU] = core::array::from_fn(|i| core::array::from_fn(|j| row_dot(&b[i], &x[j])));
            let bounds: [(f64, f64); NU] = core::array::from_fn(|i| (low - u0[i], high - u0[i]));
            if u0.iter().all(|&u| u >= low && u <= high) {
                continue;
            }
            saturated += 1;
            let nu = active_set(&q, &bounds).expect("the active set settles");
            for i in 0..NU {
                let change = -row_dot(&q[i], &nu);
                let size: f64 = (0..NU).map(|j| (q[i][j] * nu[j]).abs()).sum();
                let tol = 1e-13 * size.max(high - low);
                let (l, h) = bounds[i];
                assert!(change >= l - tol && change <= h + tol, "input {i} leaves its bounds: {change} not in [{l}, {h}]");
                if nu[i] > 0.0 {
                    assert!((change - h).abs() <= tol, "multiplier {} > 0 off the upper bound", nu[i]);
                }
                if nu[i] < 0.0 {
                    assert!((change - l).abs() <= tol, "multiplier {} < 0 off the lower bound", nu[i]);
                }
            }
        }
        assert!(saturated > 500, "only {saturated} of 2000 cases saturate: the test would not test");
    }

    /// End to end: where the ask leaves the bounds, the moved acceleration's forces
    /// (`tau + M d`, eq. 8 is affine in it) need inputs within the bounds held in by the
    /// margin (to round-off: 1e-12 of the largest input asked); where it does not, the
    /// acceleration is untouched.
    #[test]
    fn the_moved_acceleration_fits_the_rotors() {
        let mut rng = Lcg(11);
        let p = Model::PARAMETERS;
        let settings = BoundedAcceleration::default();
        let c = BoundedCoefficients::new(&settings);
        let room = settings.margin * (p.u_max - p.u_min);
        let (low, high) = (p.u_min + room, p.u_max - room);
        for _ in 0..500 {
            let (k, tau) = random_case(&mut rng, 1.0);
            let uq0: [f64; NQ] = core::array::from_fn(|_| rng.range(-5.0, 5.0));
            let mut uq = uq0;
            let moved = bound(&c, &k, &tau, (p.u_min, p.u_max), &mut uq);
            let u0 = inputs(&k, &tau);
            let inside = u0.iter().all(|&u| u >= low && u <= high);
            assert_eq!(moved, !inside);
            if !moved {
                assert_eq!(uq, uq0);
                continue;
            }
            let d: [f64; NQ] = core::array::from_fn(|j| uq[j] - uq0[j]);
            let moved_tau: [f64; NQ] = core::array::from_fn(|i| tau[i] + row_dot(&k.mass_matrix[i], &d));
            let tol = 1e-12 * u0.iter().fold(p.u_max, |a, u| a.max(u.abs()));
            for u in inputs(&k, &moved_tau) {
                assert!(u >= low - tol && u <= high + tol, "{u} not in [{low}, {high}]");
            }
        }
    }

    /// A spec without an upper bound on the inputs (`u_max` infinite): only the lower bound
    /// binds, with no margin, and every moved acceleration stays finite and fits it.
    #[test]
    fn an_absent_upper_bound_binds_nothing() {
        let mut rng = Lcg(5);
        let low = Model::PARAMETERS.u_min;
        let c = BoundedCoefficients::new(&BoundedAcceleration::default());
        let mut moved = 0;
        for _ in 0..300 {
            let (k, tau) = random_case(&mut rng, 1.0);
            let mut uq = [0.0; NQ];
            if !bound(&c, &k, &tau, (low, f64::INFINITY), &mut uq) {
                assert!(inputs(&k, &tau).iter().all(|&u| u >= low));
                continue;
            }
            moved += 1;
            assert!(uq.iter().all(|a| a.is_finite()), "{uq:?}");
            let moved_tau: [f64; NQ] = core::array::from_fn(|i| tau[i] + row_dot(&k.mass_matrix[i], &uq));
            let tol = 1e-12 * inputs(&k, &tau).iter().fold(1.0f64, |a, u| a.max(u.abs()));
            assert!(inputs(&k, &moved_tau).iter().all(|&u| u >= low - tol), "{:?}", inputs(&k, &moved_tau));
        }
        assert!(moved > 30, "only {moved} of 300 asks leave the lower bound");
    }

    /// The attitude is what is given up last: over saturated cases, the moved acceleration
    /// changes roll and pitch less (relative to its change of the other coordinates) than a
    /// metric without the attitude's weight does.
    #[test]
    fn the_attitude_is_kept_first() {
        let mut rng = Lcg(3);
        let p = Model::PARAMETERS;
        let kept = BoundedCoefficients::new(&BoundedAcceleration::default());
        let plain = BoundedCoefficients::new(&BoundedAcceleration { attitude: 0.0, ..BoundedAcceleration::default() });
        let (mut with, mut without) = (0.0, 0.0);
        for _ in 0..300 {
            let (k, tau) = random_case(&mut rng, 1.0);
            let change = |c: &BoundedCoefficients<f64>| {
                let mut uq = [0.0; NQ];
                bound(c, &k, &tau, (p.u_min, p.u_max), &mut uq);
                uq[3] * uq[3] + uq[4] * uq[4]
            };
            with += change(&kept);
            without += change(&plain);
        }
        assert!(without > 0.0 && with < 0.1 * without, "roll and pitch changed {with} with the weight, {without} without");
    }
}
