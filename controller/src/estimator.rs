//! A state estimator on the measured positions: per coordinate a third-order extended-state
//! observer (Han 2009; the bandwidth parameterisation of Gao 2003) that integrates what the
//! inner loop asked the plant for, `a = u_q - w_hat`, and corrects with the position error,
//!
//! `e = q_m - q_hat`,  `q_hat' = v_hat + l1 e`,  `v_hat' = a + w_hat + l2 e`,  `w_hat' = l3 e`,
//! `l1 = 3 omega_o`, `l2 = 3 omega_o^2`, `l3 = omega_o^3` (all three poles at `-omega_o`).
//!
//! Why: a flight stack has no velocity sensor on the base or the joints; velocities are
//! differences of sampled positions, whose noise grows as `1 / h` and whose low-pass filter
//! adds lag. The estimator's velocity comes from the model's own acceleration, corrected at
//! `omega_o`; its `w_hat` is the unmodelled acceleration the velocity observer
//! (`observer.rs`) estimates, which it replaces when on.
//!
//! Latency: motion capture reports the base `latency` late. The base coordinates' errors are
//! taken against the estimate of that instant (a ring of past estimates) and applied now,
//! the standard correction of a delayed measurement, so the law sees the base as it is now.
//! Discretised by explicit Euler at the control period (`omega_o h` stays below 0.2 in the
//! range the settings allow).

use skyarm_model::Real;

/// Most control periods of latency the ring holds.
pub const MAX_LATENCY_STEPS: usize = 16;

/// Estimator settings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Estimator {
    /// `omega_o` (rad/s) of the base coordinates and of the joints.
    pub base_bandwidth: f64,
    pub joint_bandwidth: f64,
    /// Bound on each `|w_hat|` (m/s^2 or rad/s^2).
    pub limit: f64,
    /// How late the base's positions arrive, s (a whole number of control periods, at most
    /// [`MAX_LATENCY_STEPS`]).
    pub base_latency: f64,
    /// `K_N` (1/s) while the estimator is on, in place of `Redundancy::null_damping`: its
    /// velocities are band-limited to its bandwidth, so the self-motions take a stiffer
    /// damping than on measured velocities, where 40 costs trials of the default study
    /// (docs/simulation.md, "Controller").
    pub null_damping: f64,
    /// Estimate `w_hat` and take it out of what is asked of the plant (false: a velocity
    /// estimator alone, `w_hat = 0`; eq. 8 without a disturbance estimate, the ablation
    /// `no_observer` while the estimator is on).
    pub disturbance: bool,
}

impl Default for Estimator {
    fn default() -> Self {
        Estimator { base_bandwidth: 25.0, joint_bandwidth: 25.0, limit: 50.0, base_latency: 0.0, null_damping: 40.0, disturbance: true }
    }
}

/// Gains at a control period, in the law's precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorCoefficients<T> {
    /// `(l1, l2, l3)` of the base coordinates and of the joints.
    base: (T, T, T),
    joints: (T, T, T),
    period: T,
    limit: T,
    delay: usize,
    /// `pi` and `2 pi` in the law's precision (for the Euler angles' wrap).
    pi: T,
    tau: T,
}

fn gains<T: Real>(omega: f64) -> (T, T, T) {
    (T::from_f64(3.0 * omega), T::from_f64(3.0 * omega * omega), T::from_f64(omega * omega * omega))
}

impl<T: Real> EstimatorCoefficients<T> {
    pub fn new(settings: &Estimator, period: f64) -> EstimatorCoefficients<T> {
        let delay = libm::round(settings.base_latency / period) as usize;
        EstimatorCoefficients {
            base: gains(settings.base_bandwidth),
            joints: gains(settings.joint_bandwidth),
            period: T::from_f64(period),
            // Without the disturbance estimate, `w_hat` is clamped to zero every step.
            limit: T::from_f64(if settings.disturbance { settings.limit } else { 0.0 }),
            delay: delay.min(MAX_LATENCY_STEPS - 1),
            pi: T::from_f64(core::f64::consts::PI),
            tau: T::from_f64(core::f64::consts::TAU),
        }
    }
}

/// `x - y`, for the Euler angles across their wrap.
fn difference<T: Real>(c: &EstimatorCoefficients<T>, k: usize, x: T, y: T) -> T {
    let d = x - y;
    let (pi, tau) = (c.pi, c.tau);
    match (3..6).contains(&k) {
        true if d > pi => d - tau,
        true if d < -pi => d + tau,
        _ => d,
    }
}

/// The estimator's state: estimates, the ring of past position estimates, and what the last
/// step asked the plant for.
#[derive(Clone, Copy, Debug)]
pub struct EstimatorState<T, const NQ: usize> {
    position: [T; NQ],
    velocity: [T; NQ],
    disturbance: [T; NQ],
    past: [[T; 6]; MAX_LATENCY_STEPS],
    steps: usize,
    last_applied: Option<[T; NQ]>,
}

impl<T: Real, const NQ: usize> Default for EstimatorState<T, NQ> {
    fn default() -> Self {
        EstimatorState {
            position: [T::ZERO; NQ],
            velocity: [T::ZERO; NQ],
            disturbance: [T::ZERO; NQ],
            past: [[T::ZERO; 6]; MAX_LATENCY_STEPS],
            steps: 0,
            last_applied: None,
        }
    }
}

impl<T: Real, const NQ: usize> EstimatorState<T, NQ> {
    /// Calls `f` on every number the estimator carries between steps (nothing before its
    /// first step).
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut T)) {
        if let Some(applied) = self.last_applied.as_mut() {
            let estimates = self.position.iter_mut().chain(self.velocity.iter_mut()).chain(self.disturbance.iter_mut());
            estimates.chain(applied.iter_mut()).for_each(&mut *f);
            // The ring oldest first: in memory order its meaning would turn with `steps`,
            // and a map over one period would not be the same map the next period.
            self.past.rotate_left((self.steps + 1) % MAX_LATENCY_STEPS);
            self.past.iter_mut().flatten().for_each(&mut *f);
            self.past.rotate_right((self.steps + 1) % MAX_LATENCY_STEPS);
        }
    }

    pub fn position(&self) -> &[T; NQ] {
        &self.position
    }
    pub fn velocity(&self) -> &[T; NQ] {
        &self.velocity
    }
    pub fn disturbance(&self) -> &[T; NQ] {
        &self.disturbance
    }

    /// Advances by one period with the measured positions `q` (the base's `delay` periods
    /// old). The first call starts at rest at `q`.
    /// `learn`: whether the disturbance integrates (not while the vehicle is landed).
    pub fn observe(&mut self, c: &EstimatorCoefficients<T>, q: &[T; NQ], learn: bool) {
        let Some(applied) = self.last_applied else {
            self.position = *q;
            self.past = [core::array::from_fn(|k| q[k]); MAX_LATENCY_STEPS];
            self.steps = 1;
            return;
        };
        let then = (self.steps + MAX_LATENCY_STEPS - c.delay.min(self.steps)) % MAX_LATENCY_STEPS;
        let h = c.period;
        for k in 0..NQ {
            let (l1, l2, l3) = if k < 6 { c.base } else { c.joints };
            let reference = if k < 6 { self.past[then][k] } else { self.position[k] };
            let e = difference(c, k, q[k], reference);
            let (p, v, w) = (self.position[k], self.velocity[k], self.disturbance[k]);
            self.position[k] = p + h * (v + l1 * e);
            self.velocity[k] = v + h * (applied[k] + w + l2 * e);
            if learn {
                self.disturbance[k] = (w + h * l3 * e).clamp(-c.limit, c.limit);
            }
        }
        self.steps += 1;
        let now = self.steps % MAX_LATENCY_STEPS;
        self.past[now] = core::array::from_fn(|k| self.position[k]);
    }

    /// Records what this step asked the plant for.
    pub fn applied(&mut self, a: &[T; NQ]) {
        self.last_applied = Some(*a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plant that does the asked acceleration plus a constant `w`, sensed by its positions
    /// alone (the base's three periods late): the estimator must reach the true velocity and
    /// the whole `w`. Its transient decays as `t^2 exp(-omega_o t)`, gone after 5 s at
    /// 25 rad/s; what stays is Euler's steady offset on the velocity ramp and round-off on `w`.
    #[test]
    fn estimates_velocity_and_disturbance_from_late_positions() {
        const NQ: usize = 8;
        let h = 0.002;
        let settings = Estimator { base_latency: 0.006, ..Estimator::default() };
        let c = EstimatorCoefficients::new(&settings, h);
        let mut state = EstimatorState::<f64, NQ>::default();
        let applied: [f64; NQ] = core::array::from_fn(|k| 0.3 * k as f64 - 1.0);
        let w: [f64; NQ] = core::array::from_fn(|k| 2.0 - 0.45 * k as f64);
        let (mut q, mut v) = ([0.1; NQ], [0.0; NQ]);
        // The last four positions, newest last (no heap in this crate's tests either).
        let mut history = [q; 4];
        state.observe(&c, &q, true);
        state.applied(&applied);
        for _ in 0..2500 {
            for k in 0..NQ {
                let a = applied[k] + w[k];
                q[k] += h * v[k] + 0.5 * h * h * a;
                v[k] += h * a;
            }
            history.rotate_left(1);
            history[3] = q;
            let late = history[0];
            let measured: [f64; NQ] = core::array::from_fn(|k| if k < 6 { late[k] } else { q[k] });
            state.observe(&c, &measured, true);
        }
        for k in 0..NQ {
            let a = applied[k] + w[k];
            assert!((state.disturbance()[k] - w[k]).abs() < 1e-9, "w {k}: {} vs {}", state.disturbance()[k], w[k]);
            // The velocity of now, from positions three periods old: Euler's estimate of a
            // ramp lags by a fixed O(h a) (1.5 h a here), so the bound is 2 h |a|.
            let error = (state.velocity()[k] - v[k]).abs();
            assert!(error <= 2.0 * h * a.abs() + 1e-9, "v {k}: {} vs {} (a = {a})", state.velocity()[k], v[k]);
        }
    }
}
