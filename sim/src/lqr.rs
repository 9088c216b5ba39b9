//! A hover law from the generated linearization (README, "Linearization for MPC"), flown
//! beside the paper's law through the same [`Flight`] trait.
//!
//! With `x = [q; qd]`, `w = [u; tau_m]` and the hover point `(q*, 0, w*)`,
//! `B(q*) w* = g(q*)` (`hover.rs` for `u*`, `g`'s joint rows for `tau_m*`), the kernels'
//! `linearize` gives the continuous `(A, B)`; `discretize` the map of one control period `h`
//! (semi-implicit Euler). The state is augmented with the integral of the coordinate error,
//! `z+ = z + h (q - q*)` (LQI: a constant error in thrust or centre of mass leaves no
//! steady offset), and the gain is that of the discrete Riccati equation,
//!
//! `P = Q + A^T P A - A^T P B (R + B^T P B)^-1 B^T P A`, `K = (R + B^T P B)^-1 B^T P A`,
//!
//! solved by iterating it from `P = Q` to a fixed point. The law is
//! `w = w* - K [q - q*; qd; z]`, the rotor inputs clamped to their bounds. Weights by
//! Bryson's rule: each state and input divided by the deviation one accepts.

use skyarm_controller::{ControlFault, Desired, Settings};
use skyarm_model::cholesky;
use skyarm_model::registry::ModelInfo;
use skyarm_spec::Model;

use crate::flight::{Command, Flight, Precision};

/// The deviations the LQR weights are the inverse squares of (Bryson's rule).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// Base position (m), attitude (rad), joints (rad or m).
    pub position: f64,
    pub attitude: f64,
    pub joint: f64,
    /// Velocities, per unit of the coordinate's deviation per second.
    pub rate: f64,
    /// The integral of the coordinate error, per unit of deviation times seconds.
    pub integral: f64,
    /// Rotor inputs, as a fraction of the mean hover input.
    pub rotor: f64,
    /// Joint torques, as the acceleration (rad/s^2 or m/s^2) they give the joint's own
    /// inertia `M_kk(q*)`: a light wrist gets a small torque for the same weight, so that no
    /// joint's loop is faster than the delays allow.
    pub joint_acceleration: f64,
}

impl Default for Weights {
    /// Tuned on tilthex_arm4 with seeds 1-5 and 7 of the Sec. 4.1 scenario (the report's
    /// are 1001-1005): the firmest that leaves every rotor inside its bounds on the way back
    /// from a 10 cm, 10 deg offset, and no firmer (a firmer attitude loop clamps rotors at
    /// `u_min` in the first 0.1 s; a looser one lets the rotor noise tilt the base by 1-3 deg).
    fn default() -> Self {
        Weights { position: 0.1, attitude: 0.2, joint: 0.1, rate: 0.5, integral: 0.2, rotor: 0.15, joint_acceleration: 10.0 }
    }
}

impl Weights {
    /// The diagonal of `Q` for the augmented state `[q - q*; qd; z; commands in flight]`
    /// (`n` entries): each the inverse square of its accepted deviation.
    fn state_costs(&self, nq: usize, n: usize) -> Vec<f64> {
        let deviation = |k: usize| match k {
            0..3 => self.position,
            3..6 => self.attitude,
            _ => self.joint,
        };
        (0..n)
            .map(|i| match i / nq {
                0 => 1.0 / deviation(i).powi(2),
                1 => 1.0 / (self.rate * deviation(i - nq)).powi(2),
                2 => 1.0 / (self.integral * deviation(i - 2 * nq)).powi(2),
                // The commands in flight cost nothing of themselves.
                _ => 0.0,
            })
            .collect()
    }

    /// The diagonal of `R` for `w = [u; tau_m]`: rotor inputs against the mean hover input,
    /// joint torques against the torque that gives each joint's inertia `joint_acceleration`.
    fn input_costs(&self, nu: usize, mean_hover: f64, joint_inertias: &[f64]) -> Vec<f64> {
        let rotors = std::iter::repeat_n(self.rotor * mean_hover, nu);
        rotors.chain(joint_inertias.iter().map(|m| self.joint_acceleration * m)).map(|d| 1.0 / (d * d)).collect()
    }
}

/// Why no gain could be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum LqrError {
    /// The model was compiled without derivative kernels.
    NoDerivativeKernels(String),
    /// The plant cannot hover at `q*` within its rotor bounds.
    NoHover,
    /// `M(q*)` is not positive definite.
    NotPositiveDefinite,
    /// The Riccati iteration did not settle (the pair is not stabilizable with these weights).
    NoConvergence { iterations: usize, change: f64 },
}

impl std::fmt::Display for LqrError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LqrError::NoDerivativeKernels(name) => {
                write!(f, "model {name} has no derivative kernels: add `kernels: {{derivatives: true}}` to its spec")
            }
            LqrError::NoHover => write!(f, "the model cannot hover at this state within its rotor bounds"),
            LqrError::NotPositiveDefinite => write!(f, "M(q*) is not positive definite"),
            LqrError::NoConvergence { iterations, change } => {
                write!(f, "the Riccati iteration did not settle in {iterations} iterations (last relative change {change:e})")
            }
        }
    }
}

/// The LQR hover law of one compiled model.
#[derive(Clone)]
pub struct LqrHover {
    settings: Settings,
    info: &'static ModelInfo,
    hover_q: Vec<f64>,
    hover_w: Vec<f64>,
    /// `nw x (3 nq + delay nw)`, row-major.
    gain: Vec<f64>,
    integral: Vec<f64>,
    /// The last `delay` commands' deviations from `w*`, newest first: what is still on its
    /// way to the actuators.
    in_flight: Vec<f64>,
    period: f64,
    u_min: f64,
    u_max: f64,
    /// Riccati iterations the gain took.
    pub iterations: usize,
}

/// `a b` for row-major `a` (`r x k`) and `b` (`k x c`).
fn multiply(a: &[f64], b: &[f64], r: usize, k: usize, c: usize) -> Vec<f64> {
    let mut out = vec![0.0; r * c];
    for i in 0..r {
        for j in 0..k {
            let x = a[i * k + j];
            if x != 0.0 {
                for (o, &y) in out[i * c..(i + 1) * c].iter_mut().zip(&b[j * c..(j + 1) * c]) {
                    *o += x * y;
                }
            }
        }
    }
    out
}

fn transpose(a: &[f64], r: usize, c: usize) -> Vec<f64> {
    (0..c * r).map(|i| a[(i % r) * c + i / r]).collect()
}

/// `s^-1 rhs` for a symmetric positive definite `s` (`n x n`) and `rhs` (`n x c`), by
/// Cholesky (`skyarm_model::cholesky`); `None` when `s` is not positive definite.
fn solve_spd(s: &[f64], rhs: &[f64], n: usize, c: usize) -> Option<Vec<f64>> {
    let mut l = s.to_vec();
    if !cholesky::factor_slice(&mut l, n) {
        return None;
    }
    let mut x = rhs.to_vec();
    cholesky::solve_slice(&l, n, &mut x, c);
    Some(x)
}

/// The gain of the discrete Riccati equation for `(a, b)` (`n x n`, `n x m`) and diagonal
/// weights `q` (n), `r` (m), by iteration, and the iterations it took.
pub fn riccati_gain(a: &[f64], b: &[f64], q: &[f64], r: &[f64]) -> Result<(Vec<f64>, usize), LqrError> {
    const MAX_ITERATIONS: usize = 200_000;
    const SETTLED: f64 = 1e-11;
    let (n, m) = (q.len(), r.len());
    let (at, bt) = (transpose(a, n, n), transpose(b, n, m));
    let mut p: Vec<f64> = (0..n * n).map(|i| if i % (n + 1) == 0 { q[i / n] } else { 0.0 }).collect();
    let mut change = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        let pa = multiply(&p, a, n, n, n);
        let pb = multiply(&p, b, n, n, m);
        let mut s = multiply(&bt, &pb, m, n, m);
        for (i, ri) in r.iter().enumerate() {
            s[i * m + i] += ri;
        }
        let k = solve_spd(&s, &multiply(&bt, &pa, m, n, n), m, n).ok_or(LqrError::NotPositiveDefinite)?;
        // P = Q + A^T P (A - B K).
        let closed: Vec<f64> = a.iter().zip(multiply(b, &k, n, m, n)).map(|(x, y)| x - y).collect();
        let mut next = multiply(&at, &multiply(&p, &closed, n, n, n), n, n, n);
        for (i, qi) in q.iter().enumerate() {
            next[i * n + i] += qi;
        }
        // Symmetric by construction up to round-off; kept exactly so.
        for i in 0..n {
            for j in 0..i {
                let mean = 0.5 * (next[i * n + j] + next[j * n + i]);
                next[i * n + j] = mean;
                next[j * n + i] = mean;
            }
        }
        let scale = next.iter().fold(0.0f64, |acc, x| acc.max(x.abs()));
        change = next.iter().zip(&p).fold(0.0f64, |acc, (x, y)| acc.max((x - y).abs())) / scale;
        p = next;
        if !change.is_finite() {
            break;
        }
        if change < SETTLED {
            return Ok((k, iteration));
        }
    }
    Err(LqrError::NoConvergence { iterations: MAX_ITERATIONS, change })
}

/// The discrete `(A_d, B_d)` (`2 nq x 2 nq`, `2 nq x nw`) augmented with the integral of the
/// coordinate error, `z+ = z + h (q - q*)`, and the `delay` commands in flight (newest
/// first; the plant driven by the oldest, the newest the input): the system the gain is for.
fn augmented(ad: &[f64], bd: &[f64], nq: usize, period: f64, delay: usize) -> (Vec<f64>, Vec<f64>) {
    let nx = 2 * nq;
    let nw = bd.len() / nx;
    let core = 3 * nq;
    let n = core + delay * nw;
    let mut a = vec![0.0; n * n];
    let mut b = vec![0.0; n * nw];
    for i in 0..nx {
        a[i * n..i * n + nx].copy_from_slice(&ad[i * nx..(i + 1) * nx]);
        if delay == 0 {
            b[i * nw..(i + 1) * nw].copy_from_slice(&bd[i * nw..(i + 1) * nw]);
        } else {
            // The plant is driven by the oldest command in flight.
            let oldest = core + (delay - 1) * nw;
            a[i * n + oldest..i * n + oldest + nw].copy_from_slice(&bd[i * nw..(i + 1) * nw]);
        }
    }
    for i in 0..nq {
        a[(nx + i) * n + i] = period;
        a[(nx + i) * n + nx + i] = 1.0;
    }
    for j in 0..delay {
        for c in 0..nw {
            let row = core + j * nw + c;
            if j == 0 {
                b[row * nw + c] = 1.0;
            } else {
                a[row * n + core + (j - 1) * nw + c] = 1.0;
            }
        }
    }
    (a, b)
}

impl LqrHover {
    /// The law that holds `model` (compiled as `info`) at `hover_q` at rest, at the control
    /// period of `settings` (which [`Flight::settings`] returns; the law reads nothing else
    /// of them).
    ///
    /// Commands reach the actuators `delay` control periods late: the state is augmented with
    /// the commands in flight (`w_{k-1} .. w_{k-delay}`, the plant driven by the oldest), as a
    /// flight engineer models a known transport delay. Without it, a gain tuned on the
    /// undelayed model destabilises under the 4 ms of Sec. 4.1 within 0.2 s (measured).
    pub fn new(
        info: &'static ModelInfo,
        model: &Model,
        hover_q: &[f64],
        settings: Settings,
        delay: usize,
        weights: Weights,
    ) -> Result<LqrHover, LqrError> {
        let period = settings.period;
        let kernels = info.derivatives_f64.as_ref().ok_or_else(|| LqrError::NoDerivativeKernels(info.name.to_string()))?;
        let (nq, nu) = (model.nq(), model.nu());
        let nw = nu + nq - 6;
        let (u, clamped) = crate::hover::hover_inputs(model, hover_q).ok_or(LqrError::NoHover)?;
        if clamped > 0 {
            return Err(LqrError::NoHover);
        }
        let mut gravity = vec![0.0; nq];
        (info.f64.gravity)(hover_q, hover_q, &mut gravity).map_err(|_| LqrError::NoHover)?;
        let hover_w: Vec<f64> = u.iter().copied().chain(gravity[6..].iter().copied()).collect();
        let nx = 2 * nq;
        let mut linear = vec![0.0; nx * (nx + nw)];
        (kernels.linearize)(hover_q, &vec![0.0; nq], &hover_w, &mut linear).map_err(|_| LqrError::NotPositiveDefinite)?;
        let (mut ad, mut bd) = (vec![0.0; nx * nx], vec![0.0; nx * nw]);
        skyarm_model::derivatives::discretize_flat(&linear[..nx * nx], &linear[nx * nx..], nq, period, &mut ad, &mut bd);
        let (a, b) = augmented(&ad, &bd, nq, period, delay);
        let n = 3 * nq + delay * nw;
        let mean_hover = u.iter().sum::<f64>() / nu as f64;
        let mut mass = vec![0.0; nq * nq];
        (info.f64.mass_matrix)(hover_q, hover_q, &mut mass).map_err(|_| LqrError::NotPositiveDefinite)?;
        let joint_inertias: Vec<f64> = (6..nq).map(|k| mass[k * nq + k]).collect();
        let (q, r) = (weights.state_costs(nq, n), weights.input_costs(nu, mean_hover, &joint_inertias));
        let (gain, iterations) = riccati_gain(&a, &b, &q, &r)?;
        Ok(LqrHover {
            settings,
            info,
            hover_q: hover_q.to_vec(),
            hover_w,
            gain,
            integral: vec![0.0; nq],
            in_flight: vec![0.0; delay * nw],
            period,
            u_min: model.u_min,
            u_max: model.u_max,
            iterations,
        })
    }
}

impl Flight for LqrHover {
    fn settings(&self) -> &Settings {
        &self.settings
    }
    fn set_settings(&mut self, settings: Settings) {
        self.settings = settings;
    }
    fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        self.integral.iter_mut().chain(self.in_flight.iter_mut()).for_each(f);
    }
    fn clone_box(&self) -> Box<dyn Flight> {
        Box::new(self.clone())
    }
    fn step(&mut self, q: &[f64], qd: &[f64], _desired: &Desired) -> Result<Command, ControlFault> {
        let nq = self.hover_q.len();
        if let Some(k) = q.iter().position(|x| !x.is_finite()) {
            return Err(ControlFault::NonFiniteMeasurement("q", k));
        }
        if let Some(k) = qd.iter().position(|x| !x.is_finite()) {
            return Err(ControlFault::NonFiniteMeasurement("qd", k));
        }
        let error: Vec<f64> = q.iter().zip(&self.hover_q).map(|(x, h)| x - h).collect();
        let state: Vec<f64> = error.iter().chain(qd).chain(&self.integral).chain(&self.in_flight).copied().collect();
        let (nw, n) = (self.hover_w.len(), state.len());
        let mut w = self.hover_w.clone();
        for (i, wi) in w.iter_mut().enumerate() {
            *wi -= self.gain[i * n..(i + 1) * n].iter().zip(&state).map(|(k, x)| k * x).sum::<f64>();
        }
        for (z, e) in self.integral.iter_mut().zip(&error) {
            *z += self.period * e;
        }
        let nu = nw - (nq - 6);
        let mut clamped = 0;
        for u in &mut w[..nu] {
            if *u < self.u_min || *u > self.u_max {
                clamped += 1;
                *u = u.clamp(self.u_min, self.u_max);
            }
        }
        // What was sent joins the commands in flight (newest first).
        if !self.in_flight.is_empty() {
            self.in_flight.rotate_right(nw);
            for (f, (x, h)) in self.in_flight[..nw].iter_mut().zip(w.iter().zip(&self.hover_w)) {
                *f = x - h;
            }
        }
        let position_error = error[..3].iter().map(|e| e * e).sum::<f64>().sqrt();
        let orientation_error = error[3..6].iter().map(|e| e * e).sum::<f64>().sqrt();
        Ok(Command {
            rotors: w[..nu].to_vec(),
            joints: w[nu..].to_vec(),
            clamped,
            lead_clamped: 0,
            bounded: false,
            // The LQR commands inputs directly: it asks no wrench of an allocation.
            unallocated: [f64::NAN; 6],
            position_error,
            orientation_error,
            sigma_min: f64::NAN,
            damping: 0.0,
            clearance: f64::INFINITY,
            barrier_saturated: false,
            near_singularity: false,
        })
    }
    fn end_effector(&self, q: &[f64]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut out = [0.0; 12];
        let _ = (self.info.f64.end_effector)(q, q, &mut out);
        ([out[0], out[1], out[2]], [[out[3], out[4], out[5]], [out[6], out[7], out[8]], [out[9], out[10], out[11]]])
    }
    fn disturbance(&self) -> Vec<f64> {
        vec![0.0; self.hover_q.len()]
    }
    fn base_com(&self) -> [f64; 3] {
        [0.0; 3]
    }
    fn precision(&self) -> Precision {
        Precision::F64
    }
}

/// How an LQR flight from an offset ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Recovery {
    pub model: String,
    pub seed: u64,
    /// The start's offset from the hover point: base position (m) and roll (rad).
    pub offset_position: f64,
    pub offset_roll: f64,
    pub seconds: f64,
    /// At the end: the base's distance from its hover position (m) and the angle between
    /// its attitude and the hover attitude (rad).
    pub position_error: f64,
    pub attitude_error: f64,
    /// The largest of either over the last second.
    pub last_second_position_error: f64,
    pub last_second_attitude_error: f64,
    /// Control steps' clamped rotor inputs, summed.
    pub rotor_clamps: usize,
    /// The plant's own hover inputs past their bounds (nonzero: no law can hold it).
    pub hover_clamped: usize,
    pub stop: Option<String>,
    pub riccati_iterations: usize,
}

/// The angle between two attitudes `[phi, theta, psi]`, rad.
fn attitude_angle(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (skyarm_spec::reference::base_rotation([a[0], a[1], a[2]]), skyarm_spec::reference::base_rotation([b[0], b[1], b[2]]));
    let trace: f64 = (0..3).map(|i| (0..3).map(|k| ra.0[k][i] * rb.0[k][i]).sum::<f64>()).sum();
    ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

/// Flies the LQR law of `plantable` at its hover point (1.5 m up, level, the arm bent as the
/// experiments start it) from `offset_position` m along x and `offset_roll` rad of roll, for
/// `seconds`, in `scenario` (its parameter errors, delays, noise and rotor dynamics).
pub fn recover_from_offset(
    plantable: &crate::experiments::setup::Plantable,
    scenario: crate::Scenario,
    offset_position: f64,
    offset_roll: f64,
    seconds: f64,
) -> Result<Recovery, LqrError> {
    use crate::experiments::setup::{RunOptions, bent_arm, fly, start_state};
    let model = &plantable.model;
    let hover_q = start_state(model, 1.5, &bent_arm(model));
    let settings = Settings { period: scenario.control_period, ..*plantable.controller(Precision::F64).settings() };
    let delay = (scenario.delay / scenario.control_period).round() as usize;
    let mut law = LqrHover::new(plantable.info(), model, &hover_q, settings, delay, Weights::default())?;
    let mut q0 = hover_q.clone();
    q0[0] += offset_position;
    q0[3] += offset_roll;
    let (position, rotation) = law.end_effector(&hover_q);
    let hold = crate::trajectory::Trajectory::Translate { position, rotation, offset: [0.0; 3], start: 0.0, duration: seconds };
    let seed = scenario.seed;
    let options = RunOptions { record_every: 5, stop_at_bounds: false, ..RunOptions::new(scenario) };
    let run = fly(plantable, &q0, hold, options, &mut law, (0.0, 0.0));
    let errors = |q: &[f64]| {
        let p = (0..3).map(|k| (q[k] - hover_q[k]).powi(2)).sum::<f64>().sqrt();
        (p, attitude_angle(&q[3..6], &hover_q[3..6]))
    };
    let last = run.samples.last().map_or((f64::INFINITY, f64::INFINITY), |s| errors(&s.q));
    let (mut worst_p, mut worst_a) = (0.0f64, 0.0f64);
    for s in run.samples.iter().filter(|s| s.t >= seconds - 1.0) {
        let (p, a) = errors(&s.q);
        (worst_p, worst_a) = (worst_p.max(p), worst_a.max(a));
    }
    Ok(Recovery {
        model: model.name.clone(),
        seed,
        offset_position,
        offset_roll,
        seconds,
        position_error: last.0,
        attitude_error: last.1,
        last_second_position_error: worst_p,
        last_second_attitude_error: worst_a,
        rotor_clamps: run.summary.rotor_clamps,
        hover_clamped: run.hover_clamped,
        stop: run.summary.stop.map(|(t, why)| format!("{why:?} at {t:.3} s")),
        riccati_iterations: law.iterations,
    })
}
