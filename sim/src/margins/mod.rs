//! Stability margins from the linearisation of the closed loop at hover (docs/simulation.md,
//! "Margins"). Over one control period the closed loop is a map `x_{k+1} = F(x_k)` of its
//! state: the plant's `q`, `qd` and rotor speeds, the commands on their way to the
//! actuators, the sensors' memory and the law's own states (`ClosedLoop::visit_states`,
//! `Flight::visit_states`), with noise and quantisation off. Its fixed point at hover `x*` is
//! found by Newton on `F(x) - x`, its Jacobian `A = dF/dx (x*)` by central differences of the
//! simulator's own step, and hover is locally stable when the spectral radius `rho(A) < 1`.
//! A margin is the smallest magnitude of one error kind, alone, at which `rho` reaches 1
//! (bisection). It is a statement about hover: saturation, manoeuvres and noise are not in it.

pub mod beside;
mod dense;
mod eigen;
pub mod envelope;
mod kinds;
pub mod report;
mod search;

pub use dense::{Complex, eigenvector, solve};
pub use eigen::eigenvalues;
pub use kinds::{ErrorKind, FROM_REST, Margin, linearize_with, margin, margins};
pub use search::{Boundary, Steps, boundary};

use skyarm_spec::Model;

use crate::flight::Flight;
use crate::sensors::plant_state_at_rest;
use crate::simulation::ClosedLoop;
use crate::trajectory::Trajectory;
use crate::{Scenario, Simulation};

/// The closed loop of a hover: the law (configured), the plant and its start.
pub struct Hover<'a> {
    /// The law's (nominal) model.
    pub nominal: &'a Model,
    pub law: Box<dyn Flight>,
    pub scenario: Scenario,
    /// The plant and the base frame's offset from its centre of mass (m, in R).
    pub plant: Model,
    pub com: [f64; 3],
    /// Each rotor's time constant, s (the scenario's for all when `None`).
    pub rotor_time_constants: Option<Vec<f64>>,
    pub q0: Vec<f64>,
    /// The warm-up's end (`warm_up`), once computed.
    pub warm: std::sync::OnceLock<Result<Vec<f64>, String>>,
}

impl Clone for Hover<'_> {
    fn clone(&self) -> Self {
        Hover {
            nominal: self.nominal,
            law: self.law.clone_box(),
            scenario: self.scenario.clone(),
            plant: self.plant.clone(),
            com: self.com,
            rotor_time_constants: self.rotor_time_constants.clone(),
            q0: self.q0.clone(),
            warm: self.warm.clone(),
        }
    }
}

/// The linearisation at the fixed point.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Linearization {
    pub spectral_radius: f64,
    /// Eigenvalues of `A`, `(re, im)`, largest modulus first.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The slowest modes (largest modulus first; one of each complex pair); empty from a
    /// probe of a bisection until [`Hover::with_modes`] adds them.
    pub modes: Vec<Mode>,
    pub states: usize,
    /// `|F(x*) - x*|_inf` at the end of Newton's iterations, and how many it took.
    pub residual: f64,
    pub newton_steps: usize,
    /// The loop state linearised at (the start of a continuation to a nearby plant).
    #[serde(skip)]
    pub state: Vec<f64>,
    /// `A`, row-major (for the modes' eigenvectors).
    #[serde(skip)]
    jacobian: Vec<f64>,
    /// The loop linearised, at `state`: what the states leave out (the navigation filter's
    /// covariances, the rotor identification's estimates) as they were there.
    #[serde(skip)]
    at: Option<At>,
}

/// The loop of a linearisation (`Linearization::at`).
#[derive(Clone)]
pub struct At(Snapshot);

impl std::fmt::Debug for At {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the loop at step {}", self.0.step)
    }
}

/// The growth that counts as a loss of stability: a mode that grows by `e` within
/// `GROWTH_HORIZON` s, `|z| >= exp(T / GROWTH_HORIZON)` for the control period `T`. A law
/// that damps the arm's self-motion but gives its position no stiffness leaves modes at
/// `|z| = 1 - 1e-6` or so (e-folding in tens of minutes, `skyarm margins` lists them), which
/// the smallest error tips past 1 into a drift as slow: a flight of the study's 16 s does
/// not see it, nor should a margin. 10 s is the length of the margins' check flights.
pub const GROWTH_HORIZON: f64 = 10.0;

/// `exp(T / GROWTH_HORIZON)`: the spectral radius at which a margin is reached, for a map
/// over `T` s.
pub fn critical_radius(period: f64) -> f64 {
    (period / GROWTH_HORIZON).exp()
}

/// One mode of the linearised loop: an eigenvalue `z` of `A` and what it means in
/// continuous time, `s = ln(z) / T` for the control period `T`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Mode {
    /// `(re, im)` of `z`.
    pub eigenvalue: (f64, f64),
    pub modulus: f64,
    /// `Im(s) / 2 pi`, Hz (0 for a real mode; a negative real `z` is at the Nyquist rate).
    pub frequency_hz: f64,
    /// `-Re(s) / |s|` (1 for a decaying real mode, 0 on the unit circle, < 0 growing).
    pub damping_ratio: f64,
    /// `-1 / Re(s)`, s: the time the mode takes to shrink by e (negative: to grow).
    pub time_constant_s: f64,
    /// The plant coordinates it moves, each as `|v_i|` of its eigenvector over the largest
    /// among the plant's `q` (those at 0.1 or more, largest first).
    pub coordinates: Vec<(String, f64)>,
}

impl Mode {
    fn new(z: (f64, f64), period: f64, coordinates: Vec<(String, f64)>) -> Mode {
        let modulus = z.0.hypot(z.1);
        let (sigma, omega) = (modulus.ln() / period, z.1.atan2(z.0).abs() / period);
        Mode {
            eigenvalue: z,
            modulus,
            frequency_hz: omega / std::f64::consts::TAU,
            damping_ratio: -sigma / sigma.hypot(omega),
            time_constant_s: -1.0 / sigma,
            coordinates,
        }
    }

    /// In words, for a margin's `limited_by`.
    pub fn describe(&self) -> String {
        let what = if self.eigenvalue.1 == 0.0 {
            format!("a real mode (eigenvalue {:.5})", self.eigenvalue.0)
        } else {
            format!("an oscillation at {:.2} Hz (|eigenvalue| {:.5})", self.frequency_hz, self.modulus)
        };
        let moves: Vec<String> = self.coordinates.iter().take(3).map(|(c, w)| format!("{c} {w:.2}")).collect();
        if moves.is_empty() { what } else { format!("{what} moving {}", moves.join(", ")) }
    }
}

/// Newton's steps at most (each a Jacobian).
const NEWTON_STEPS: usize = 3;

/// How many modes a linearisation reports.
const MODES: usize = 6;

/// The loop and the law at the start of a control period.
struct Snapshot {
    flow: ClosedLoop,
    law: Box<dyn Flight>,
    step: usize,
}

impl Clone for Snapshot {
    fn clone(&self) -> Self {
        Snapshot { flow: self.flow.clone(), law: self.law.clone_box(), step: self.step }
    }
}

impl Snapshot {
    fn state(&mut self) -> Vec<f64> {
        let mut x = Vec::new();
        self.flow.visit_states(&mut |v| x.push(*v));
        self.law.visit_states(&mut |v| x.push(*v));
        x
    }

    fn set(&mut self, x: &[f64]) {
        let mut values = x.iter();
        let mut write = |v: &mut f64| *v = *values.next().expect("a state of the loop's size");
        self.flow.visit_states(&mut write);
        self.law.visit_states(&mut write);
    }
}

/// Warm-up before the linearisation, 2 s: the law's filters take their first steps and a
/// stable loop settles near its fixed point (Newton does the rest).
const WARM_UP_PERIODS: usize = 1000;

impl Hover<'_> {
    fn simulation<'b>(&'b self, law: &'b mut dyn Flight, trajectory: Trajectory) -> Simulation<'b> {
        Simulation {
            scenario: self.scenario.clone(),
            bounds: Default::default(),
            controller: law,
            model: self.nominal,
            trajectory,
            record_every: 0,
            stop_at_bounds: false,
            obstacles: Vec::new(),
            cylinder: (0.0, 0.0),
            plant: Some(self.plant.clone()),
        }
    }

    fn hold(&self) -> Trajectory {
        let (position, rotation) = self.law.end_effector(&self.q0);
        Trajectory::TurnInPlace { position, rotation, angle: 0.0, start: 0.0, duration: 1e9 }
    }

    /// The loop at rest at `q0` with this plant's errors, before its first step.
    fn at_rest(&self, sim: &mut Simulation) -> ClosedLoop {
        let (mut flow, _, _) = sim.start(&self.q0);
        flow.set_com(self.com);
        flow.plant.q = plant_state_at_rest(&self.q0, self.com);
        if let Some(lags) = &self.rotor_time_constants {
            flow.plant.rotor_time_constants.clone_from(lags);
        }
        flow
    }

    /// The loop after `periods` control periods from rest, or from the loop state `start`
    /// (another plant's, of the same size: a step of a continuation).
    fn settle(&self, start: Option<&[f64]>, periods: usize) -> Result<Snapshot, String> {
        let trajectory = self.hold();
        let mut law = self.law.clone_box();
        let flow = self.at_rest(&mut self.simulation(law.as_mut(), trajectory.clone()));
        let mut snapshot = Snapshot { flow, law, step: 0 };
        if let Some(x) = start {
            // The first periods fill the delay line and the sensors' memory; then the state
            // is overwritten with `start`. With the IMU suite the loop is periodic in
            // `map_periods`, and `start` is at that phase (the warm-up is a whole number of
            // maps): so is the loop it is written into.
            let filled = 2 + (self.scenario.delay / self.scenario.control_period).ceil() as usize;
            let maps = self.map_periods();
            for _ in 0..filled.div_ceil(maps) + 1 {
                snapshot = self.run(snapshot, maps, &trajectory)?;
                if snapshot.state().len() == x.len() {
                    break;
                }
            }
            if snapshot.state().len() != x.len() {
                return Err("a continuation between loops of different sizes".into());
            }
            snapshot.set(x);
        }
        // Whole maps, so that a continuation's next start is at the same phase.
        self.run(snapshot, periods.div_ceil(self.map_periods()) * self.map_periods(), &trajectory)
    }

    /// The loop state after `periods` control periods from `start` (a nearby plant's).
    pub fn settle_from(&self, start: &[f64], periods: usize) -> Result<Vec<f64>, String> {
        Ok(self.settle(Some(start), periods)?.state())
    }

    /// `s` after `periods` more control periods.
    fn run(&self, mut s: Snapshot, periods: usize, trajectory: &Trajectory) -> Result<Snapshot, String> {
        {
            let mut sim = self.simulation(s.law.as_mut(), trajectory.clone());
            for _ in 0..periods * s.flow.steps_per_control {
                if s.flow.advance(&mut sim, s.step, false).is_break() {
                    return Err(format!("the hover stopped: {}", s.flow.stop().unwrap_or_default()));
                }
                s.step += 1;
            }
        }
        Ok(s)
    }

    /// How a small kick grows: from the loop `lin` linearised (of this hover), two flights of
    /// `duration` s, one with the base's pitch rate kicked by `kick` rad/s; their plants'
    /// largest `q` difference every control period (the perturbation's own evolution,
    /// whatever slow drift both share), and why a flight stopped if one did.
    pub fn kicked(&self, lin: &Linearization, kick: f64, duration: f64) -> Result<(Vec<f64>, Option<String>), String> {
        let trajectory = self.hold();
        // The loop linearised holds `lin.state` (Newton's last); without it, a loop at rest
        // with the state written in.
        let still = match &lin.at {
            Some(At(loop_there)) => loop_there.clone(),
            None => self.settle(Some(&lin.state), 0)?,
        };
        let mut kicked = still.clone();
        let mut x = kicked.state();
        let nq = self.nominal.joints.len() + 6;
        x[nq + 4] += kick;
        kicked.set(&x);
        let (mut a, mut b) = (still, kicked);
        let mut out = Vec::new();
        for _ in 0..(duration / self.scenario.control_period).round() as usize {
            (a, b) = match (self.run(a, 1, &trajectory), self.run(b, 1, &trajectory)) {
                (Ok(a), Ok(b)) => (a, b),
                (Err(e), _) | (_, Err(e)) => return Ok((out, Some(e))),
            };
            out.push(a.flow.plant.q.iter().zip(&b.flow.plant.q).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())));
        }
        Ok((out, None))
    }

    /// Flies the hover from rest for `duration` s (the check of a margin by simulation):
    /// the plant's `q` every control period, and why the flight stopped if it did.
    pub fn fly(&self, duration: f64) -> (Vec<Vec<f64>>, Option<String>) {
        let mut law = self.law.clone_box();
        let mut sim = self.simulation(law.as_mut(), self.hold());
        let mut flow = self.at_rest(&mut sim);
        let steps = (duration / self.scenario.sim_dt).round() as usize;
        let mut qs = Vec::new();
        for step in 0..steps {
            if step.is_multiple_of(flow.steps_per_control) {
                qs.push(flow.plant.q.clone());
            }
            if flow.advance(&mut sim, step, false).is_break() {
                return (qs, flow.stop());
            }
        }
        (qs, None)
    }

    /// The control periods the map `F` spans: one, or with the IMU suite as many as one
    /// motion-capture sample takes when it comes slower (the loop is then periodic in that,
    /// not in one period; a rate that is no whole fraction of the control rate makes no
    /// periodic loop and is linearised over the nearest whole number). The sensing without
    /// the suite samples the motion capture every control period.
    pub fn map_periods(&self) -> usize {
        let rate = self.scenario.motion_capture_rate;
        match self.scenario.imu {
            Some(_) if rate > 0.0 => (1.0 / (rate * self.scenario.control_period)).round().max(1.0) as usize,
            _ => 1,
        }
    }

    /// The time the map `F` spans, s.
    pub fn map_period(&self) -> f64 {
        self.map_periods() as f64 * self.scenario.control_period
    }

    /// `F(x)`: [`Hover::map_periods`] control periods from `base` with its state set to `x`.
    fn period(&self, base: &Snapshot, x: &[f64], trajectory: &Trajectory) -> Result<Vec<f64>, String> {
        let mut s = base.clone();
        s.set(x);
        Ok(self.run(s, self.map_periods(), trajectory)?.state())
    }

    /// `dF/dx` at `x`, row-major, by central differences with steps `1e-6 max(1, |x_i|)`
    /// (the truncation error ~1e-12 relative for these smooth maps, round-off ~1e-10).
    fn jacobian(&self, base: &Snapshot, x: &[f64], trajectory: &Trajectory) -> Result<Vec<f64>, String> {
        let n = x.len();
        let mut a = vec![0.0; n * n];
        for j in 0..n {
            let h = 1e-6 * x[j].abs().max(1.0);
            let (mut plus, mut minus) = (x.to_vec(), x.to_vec());
            plus[j] += h;
            minus[j] -= h;
            let (fp, fm) = (self.period(base, &plus, trajectory)?, self.period(base, &minus, trajectory)?);
            for i in 0..n {
                a[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        Ok(a)
    }

    /// The linearisation at hover, after a warm-up from rest.
    pub fn linearize(&self) -> Result<Linearization, String> {
        Ok(self.with_modes(self.probe()?))
    }

    /// The loop state after the warm-up from rest (the start of a continuation), computed
    /// once per hover (and kept by its clones).
    pub fn warm_up(&self) -> Result<Vec<f64>, String> {
        self.warm.get_or_init(|| Ok(self.settle(None, WARM_UP_PERIODS)?.state())).clone()
    }

    /// The spectral radius alone (no modes).
    pub fn spectral_radius(&self) -> Result<f64, String> {
        Ok(self.probe()?.spectral_radius)
    }

    /// The linearisation after the warm-up, without modes.
    fn probe(&self) -> Result<Linearization, String> {
        self.linearize_at(self.settle(None, WARM_UP_PERIODS)?)
    }

    /// `lin` with its slowest modes: their eigenvectors cost several times the eigenvalues,
    /// so the probes of a bisection go without.
    pub fn with_modes(&self, mut lin: Linearization) -> Linearization {
        lin.modes = self.modes(&lin.jacobian, lin.states, &lin.eigenvalues);
        lin
    }

    /// The linearisation (without modes) after `periods` from the loop state `start` of a
    /// nearby plant.
    pub fn linearize_from(&self, start: &[f64], periods: usize) -> Result<Linearization, String> {
        self.linearize_at(self.settle(Some(start), periods)?)
    }

    /// The fixed point near `base` (Newton on `F(x) - x`) and the linearisation there.
    /// Newton stops when a step no longer lowers the residual: along the arm's self-motion
    /// the loop may restore so weakly (eigenvalues within 1e-4 of 1) that the fixed point
    /// lies beyond the quadratic model's reach; the loop then drifts slowly and is
    /// linearised where it is (`residual` says how far from a fixed point).
    fn linearize_at(&self, mut base: Snapshot) -> Result<Linearization, String> {
        let trajectory = self.hold();
        let mut x = base.state();
        let n = x.len();
        let mut newton_steps = 0;
        let residual_of = |x: &[f64]| -> Result<f64, String> {
            let f = self.period(&base, x, &trajectory)?;
            Ok(f.iter().zip(x).fold(0.0f64, |m, (f, v)| m.max((f - v).abs())))
        };
        let mut residual = residual_of(&x)?;
        let mut a = self.jacobian(&base, &x, &trajectory)?;
        let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        while residual > 1e-11 * scale && newton_steps < NEWTON_STEPS {
            let fx = self.period(&base, &x, &trajectory)?;
            let r: Vec<f64> = fx.iter().zip(&x).map(|(f, v)| v - f).collect();
            let mut m = a.clone();
            (0..n).for_each(|i| m[i * n + i] -= 1.0);
            let Some(dx) = solve(&m, n, &r) else { break };
            // The step halved until the residual falls (a full step from far away may leave
            // the region where F is defined), at most 4 times.
            let better = [1.0, 0.5, 0.25, 0.125].into_iter().find_map(|step| {
                let trial: Vec<f64> = x.iter().zip(&dx).map(|(v, d)| v + step * d).collect();
                residual_of(&trial).ok().filter(|r| *r < residual).map(|r| (trial, r))
            });
            let Some((next, r)) = better else { break };
            (x, residual) = (next, r);
            a = self.jacobian(&base, &x, &trajectory)?;
            newton_steps += 1;
        }
        base.set(&x);
        if let Some(i) = a.iter().position(|v| !v.is_finite()) {
            return Err(format!("the loop's Jacobian is not finite (entry {}, {})", i / n, i % n));
        }
        let mut values = eigenvalues(&a, n).ok_or("the QR iteration did not converge")?;
        values.sort_by(|p, q| q.0.hypot(q.1).total_cmp(&p.0.hypot(p.1)));
        let spectral_radius = values.first().map_or(0.0, |v| v.0.hypot(v.1));
        Ok(Linearization {
            spectral_radius,
            eigenvalues: values,
            modes: Vec::new(),
            states: n,
            residual,
            newton_steps,
            state: x,
            jacobian: a,
            at: Some(At(base)),
        })
    }

    /// The [`MODES`] slowest modes with the plant coordinates they move (the plant's `q` is
    /// the first `nq` states: `ClosedLoop::visit_states`).
    fn modes(&self, a: &[f64], n: usize, values: &[(f64, f64)]) -> Vec<Mode> {
        let names = coordinate_names(self.nominal);
        let nq = names.len().min(n);
        values
            .iter()
            .filter(|z| z.1 >= 0.0)
            .take(MODES)
            .map(|&z| {
                let coordinates = eigenvector(a, n, Complex(z.0, z.1)).map_or(Vec::new(), |v| {
                    let largest = v[..nq].iter().fold(0.0f64, |m, c| m.max(c.norm()));
                    let mut moved: Vec<(String, f64)> = (0..nq)
                        .map(|i| (names[i].clone(), if largest > 0.0 { v[i].norm() / largest } else { 0.0 }))
                        .filter(|(_, w)| *w >= 0.1)
                        .collect();
                    moved.sort_by(|p, q| q.1.total_cmp(&p.1));
                    moved
                });
                Mode::new(z, self.map_period(), coordinates)
            })
            .collect()
    }
}

/// `threads`, or one per core for 0.
pub fn workers(threads: usize) -> usize {
    if threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { threads }
}

/// `f(worker, job)` over `jobs`, one scoped thread per worker state (a loop's copy where the
/// law is `Send` but not `Sync`), the results in the jobs' order.
fn parallel<W: Send, J: Sync, R: Send>(workers: Vec<W>, jobs: &[J], f: impl Fn(&W, &J) -> R + Sync) -> Vec<R> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out: std::sync::Mutex<Vec<Option<R>>> = std::sync::Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for worker in workers {
            let (next, out, f) = (&next, &out, &f);
            s.spawn(move || {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let r = f(&worker, job);
                    out.lock().expect("no worker panics holding the lock")[i] = Some(r);
                }
            });
        }
    });
    out.into_inner().expect("the workers are done").into_iter().map(|r| r.expect("every job ran")).collect()
}

/// The generalised coordinates' names: the base's position and Euler angles (docs/spec.md),
/// then the joints'.
pub fn coordinate_names(model: &Model) -> Vec<String> {
    let base = ["base_x", "base_y", "base_z", "base_roll", "base_pitch", "base_yaw"].map(String::from);
    base.into_iter().chain(model.joints.iter().map(|j| j.name.clone())).collect()
}
