//! `skyarm bench`: generated kernels (f64, f32) against the numeric reference on the same
//! random states, in one process and one run, so that the figures compare as ratios.
//! Each figure is the median over rounds of the mean time per call over all states, after a
//! warm-up round; within a round the f64, f32 and numeric versions of a quantity take turns,
//! and each speedup is the median of the per-round ratios. Results pass through `black_box`
//! so that nothing is optimised away.

use std::hint::black_box;

use serde::Serialize;
use skyarm_model::registry::ModelInfo;
use skyarm_sim::timing::{interleaved, median, time};
use skyarm_spec::Model;
use skyarm_spec::reference::{Reference, allocation};
use skyarm_spec::sample::{Rng, random_state};

use skyarm_sim::PlantStep;

pub use super::timed::Times;
use super::timed::{DERIVATIVES, QUANTITIES, Timed, derivative_kernel, kernel};

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub model: String,
    pub nq: usize,
    pub nu: usize,
    pub states: usize,
    pub rounds: usize,
    pub generated_f64: Times,
    pub generated_f32: Times,
    pub numeric: Times,
    /// numeric / generated f64 per quantity: the median over rounds of each round's ratio.
    pub speedup_f64: Times,
    /// One step of the no_std control law (kernels, damped inverse, redundancy, allocation,
    /// rotor lead, observer) in f64 and in f32, ns.
    pub controller_step: f64,
    pub controller_step_f32: f64,
    /// f64, the same states asked to accelerate sideways at 3 g: the joint acceleration
    /// bounded by the rotors (`bounded_acceleration.rs`) in the given fraction of the steps.
    pub controller_step_saturated: f64,
    pub controller_step_saturated_fraction: f64,
    /// f64 with the velocity observer in place of the momentum observer, interleaved.
    pub controller_step_velocity_observer: f64,
    /// f64 along a smooth path (`skyarm_sim::registry::StepTimes::smooth`), with the
    /// momentum observer and with the velocity observer, interleaved.
    pub controller_step_smooth: f64,
    pub controller_step_smooth_velocity_observer: f64,
    /// f64 along a closed-loop flight of the nominal model (`StepTimes::flight`): the
    /// steps a flight computer runs, where the random states above are unrelated from one
    /// step to the next and bound the acceleration in nearly every step. The fraction of
    /// its steps that bounded the acceleration, or why it could not be flown.
    pub controller_step_flight: Option<f64>,
    pub controller_step_flight_bounded_fraction: Option<f64>,
    pub controller_step_flight_error: Option<String>,
    /// The navigation filter (`skyarm_sim::sensors::navigation_times`): an IMU sample and a
    /// motion-capture fix 5 samples late, ns, in f64 (64 states kept, as the simulator) and
    /// f32 (16, as the firmware); and the controller step plus one fix, f64.
    pub navigation_f64: skyarm_sim::sensors::NavigationTimes,
    pub navigation_f32: skyarm_sim::sensors::NavigationTimes,
    pub controller_step_and_fix: f64,
    /// The closed-loop flight's step plus one fix, f64 (the budget of a step with the filter).
    pub controller_step_flight_and_fix: Option<f64>,
    pub sim_step: f64,
    pub codegen_ms: f64,
    /// Operation counts by quantity, before and after optimisation (as `skyarm stats`).
    pub ops: serde_json::Map<String, serde_json::Value>,
    /// Arithmetic operations per nanosecond each f64 kernel achieves: its additions,
    /// multiplications, negations and divisions after optimisation (sine-cosine pairs not
    /// counted) over its time.
    pub ops_per_ns: Times,
    /// The clock /proc/cpuinfo reports (GHz; a virtual machine reports the nominal clock, not
    /// the turbo one it may run at), and `ops_per_ns` per cycle of that clock, against
    /// `scalar_peak_ops_per_cycle`: the headroom of straight-line scalar code. Above the peak
    /// means a faster real clock or vectorised code; without performance counters the two
    /// cannot be told apart here.
    pub cpu_ghz: Option<f64>,
    pub ops_per_cycle: Option<Times>,
    /// Two: the two floating-point ports of these Xeons each start one scalar add or
    /// multiply a cycle.
    pub scalar_peak_ops_per_cycle: f64,
    /// The batched kernels' best width in each precision at the widest instruction set here
    /// (`batched.rs`; null in a binary built without `--features batched`), and every width at
    /// every instruction set.
    pub batched_f64: Option<super::batched::Batched>,
    pub batched_f32: Option<super::batched::Batched>,
    pub batched_isa: Option<&'static str>,
    pub batched_all: Vec<super::batched::Batched>,
    /// Why the batched figures are null, where they are.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub batched_note: Option<&'static str>,
    /// The fused kernels against the portable ones (`fused.rs`; null in a binary built
    /// without `--features fused` or on a CPU without FMA).
    pub fused: Option<super::fused::Fused>,
}

/// The first `cpu MHz` of /proc/cpuinfo, in GHz.
fn cpu_ghz() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("cpu MHz"))?;
    line.split(':').nth(1)?.trim().parse::<f64>().ok().map(|mhz| mhz / 1e3)
}

/// Arithmetic operations of each timed kernel per nanosecond over `ghz` (1 for per
/// nanosecond, the clock for per cycle).
fn ops_rate(stats: &super::codegen::Stats, times: &Times, ghz: f64) -> Times {
    let arithmetic = |name: &str| {
        stats.quantities.iter().find(|q| q.quantity == name).map_or(f64::NAN, |q| q.after.add + q.after.mul + q.after.neg + q.after.div)
    };
    let per_cycle = |name: &str, ns: f64| arithmetic(name) / (ns * ghz);
    Times {
        M: per_cycle("mass_matrix", times.M),
        c: per_cycle("coriolis", times.c),
        g: per_cycle("gravity", times.g),
        nle: per_cycle("nonlinear_effects", times.nle),
        J: per_cycle("jacobian", times.J),
        Jdot: per_cycle("jacobian_dot", times.Jdot),
        Gw: per_cycle("allocation", times.Gw),
        all: per_cycle("all (evaluate)", times.all),
        rnea_derivatives: times.rnea_derivatives.map(|t| per_cycle("rnea_derivatives", t)),
        forward_dynamics_derivatives: times.forward_dynamics_derivatives.map(|t| per_cycle("forward_dynamics_derivatives", t)),
        linearize: times.linearize.map(|t| per_cycle("linearize", t)),
    }
}

/// The reference and its output buffers.
struct Numeric<'a> {
    model: &'a Model,
    reference: Reference,
    m: Vec<f64>,
    v: Vec<f64>,
    j: Vec<f64>,
    gw: Vec<f64>,
    /// The acceleration and inputs the derivative kernels are timed at.
    qdd: Vec<f64>,
    w: Vec<f64>,
}

impl Numeric<'_> {
    fn run(&mut self, quantity: Timed, q: &[f64], qd: &[f64]) {
        let (q, qd) = (black_box(q), black_box(qd));
        let r = &mut self.reference;
        match quantity {
            Timed::MassMatrix => r.mass_matrix_into(&mut self.m, q),
            Timed::Coriolis => r.coriolis_into(&mut self.v, q, qd),
            Timed::Gravity => r.gravity_into(&mut self.v, q),
            Timed::NonlinearEffects => r.bias_into(&mut self.v, q, qd),
            Timed::Jacobian => r.jacobian_into(&mut self.j, q),
            Timed::JacobianDot => r.jacobian_dot_into(&mut self.j, q, qd),
            Timed::Allocation => allocation(self.model, [q[3], q[4], q[5]], &mut self.gw),
            Timed::RneaDerivatives => {
                black_box(r.inverse_dynamics_derivatives(q, qd, black_box(&self.qdd)));
            }
            Timed::ForwardDynamicsDerivatives => {
                black_box(r.forward_dynamics_derivatives(q, qd, black_box(&self.w)).ok());
            }
            Timed::Linearize => {
                black_box(r.linearize(q, qd, black_box(&self.w)).ok());
            }
            // Everything the kernels' `evaluate` returns, each by the reference's own algorithm.
            Timed::All => {
                r.mass_matrix_into(&mut self.m, q);
                black_box(&self.m);
                r.coriolis_into(&mut self.v, q, qd);
                black_box(&self.v);
                r.gravity_into(&mut self.v, q);
                black_box(&self.v);
                r.jacobian_into(&mut self.j, q);
                black_box(&self.j);
                r.jacobian_dot_into(&mut self.j, q, qd);
                black_box(&self.j);
                allocation(self.model, [q[3], q[4], q[5]], &mut self.gw);
                black_box(r.end_effector(q));
            }
        }
        black_box((&self.m, &self.v, &self.j, &self.gw));
    }
}

/// Generated f64, generated f32 and numeric times per quantity, and the median over rounds
/// of each round's numeric / f64 ratio.
fn compare(info: &ModelInfo, model: &Model, states: &States, rounds: usize) -> [Times; 4] {
    let mut figures: [Times; 4] = Default::default();
    let mut numeric = Numeric {
        model,
        reference: Reference::new(model),
        m: vec![0.0; model.nq() * model.nq()],
        v: vec![0.0; model.nq()],
        j: vec![0.0; 6 * model.nq()],
        gw: vec![0.0; 6 * model.nu()],
        qdd: states.qdd.clone(),
        w: states.w.clone(),
    };
    let mut out64 = vec![0.0f64; info.layout().len()];
    let mut out32 = vec![0.0f32; info.layout().len()];
    for quantity in QUANTITIES {
        let ((k64, len), (k32, _)) = (kernel(&info.f64, info, quantity), kernel(&info.f32, info, quantity));
        let mut f64_kernel = |i: usize| {
            let r = k64(black_box(&states.q[i]), black_box(&states.qd[i]), &mut out64[..len]);
            black_box((&r, &out64));
        };
        let mut f32_kernel = |i: usize| {
            let r = k32(black_box(&states.q32[i]), black_box(&states.qd32[i]), &mut out32[..len]);
            black_box((&r, &out32));
        };
        let mut reference = |i: usize| numeric.run(quantity, &states.q[i], &states.qd[i]);
        let t = interleaved(rounds, states.q.len(), &mut [&mut f64_kernel, &mut f32_kernel, &mut reference]);
        record(&mut figures, quantity, &t);
    }
    if let (Some(d64), Some(d32)) = (&info.derivatives_f64, &info.derivatives_f32) {
        let (w32, qdd32): (Vec<f32>, Vec<f32>) =
            (states.w.iter().map(|&x| x as f32).collect(), states.qdd.iter().map(|&x| x as f32).collect());
        let longest =
            derivative_kernel(d64, info, Timed::ForwardDynamicsDerivatives).1.max(derivative_kernel(d64, info, Timed::Linearize).1);
        let (mut out64, mut out32) = (vec![0.0f64; longest], vec![0.0f32; longest]);
        for quantity in DERIVATIVES {
            let ((k64, len), (k32, _)) = (derivative_kernel(d64, info, quantity), derivative_kernel(d32, info, quantity));
            // The inverse dynamics' at the benchmark's acceleration, the others at its inputs.
            let (third64, third32) = if quantity == Timed::RneaDerivatives { (&states.qdd, &qdd32) } else { (&states.w, &w32) };
            let mut f64_kernel = |i: usize| {
                let r = k64(black_box(&states.q[i]), black_box(&states.qd[i]), black_box(third64), &mut out64[..len]);
                black_box((&r, &out64));
            };
            let mut f32_kernel = |i: usize| {
                let r = k32(black_box(&states.q32[i]), black_box(&states.qd32[i]), black_box(third32), &mut out32[..len]);
                black_box((&r, &out32));
            };
            let mut reference = |i: usize| numeric.run(quantity, &states.q[i], &states.qd[i]);
            let t = interleaved(rounds, states.q.len(), &mut [&mut f64_kernel, &mut f32_kernel, &mut reference]);
            record(&mut figures, quantity, &t);
        }
    }
    figures
}

/// The medians of one quantity's interleaved times (`t`: f64, f32, numeric) into
/// `[generated f64, generated f32, numeric, speedup]`, the speedup the median of the
/// per-round ratios.
fn record(figures: &mut [Times; 4], quantity: Timed, t: &[Vec<f64>]) {
    for (times, side) in figures.iter_mut().zip(t) {
        times.set(quantity, median(side));
    }
    let ratios: Vec<f64> = t[2].iter().zip(&t[0]).map(|(n, g)| n / g).collect();
    figures[3].set(quantity, median(&ratios));
}

/// The random states, in both precisions.
struct States {
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    q32: Vec<Vec<f32>>,
    qd32: Vec<Vec<f32>>,
    /// One acceleration and one input `w = [u; tau_m]` (hover thrust, no joint torque) for
    /// the derivative kernels.
    qdd: Vec<f64>,
    w: Vec<f64>,
}

/// The whole benchmark on `states` random states of `info`.
pub fn bench(info: &'static ModelInfo, states: usize, rounds: usize) -> Result<Report, String> {
    let model = skyarm_sim::compiled_model(info);
    let mut rng = Rng::new(1000);
    let (q, qd): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (0..states).map(|_| random_state(&model, &mut rng, 80f64.to_radians(), 3.0)).unzip();
    let narrow = |v: &[Vec<f64>]| v.iter().map(|x| x.iter().map(|&y| y as f32).collect()).collect::<Vec<Vec<f32>>>();
    let hover_input = model.total_mass() * model.gravity.norm() / (model.k_f * model.nu() as f64);
    let w = (0..model.nu() + model.joints.len()).map(|k| if k < model.nu() { hover_input } else { 0.0 }).collect();
    let qdd = (0..model.nq()).map(|_| rng.range(-3.0, 3.0)).collect();
    let random = States { q32: narrow(&q), qd32: narrow(&qd), q: q.clone(), qd: qd.clone(), qdd, w };
    let [g64, g32, num, speedup] = compare(info, &model, &random, rounds);
    // Near hover: roll and pitch of the random states scaled down.
    let hover: Vec<Vec<f64>> =
        q.iter().map(|x| x.iter().enumerate().map(|(k, v)| if k == 3 || k == 4 { v * 0.1 } else { *v }).collect()).collect();
    let steps = skyarm_sim::registry::find(info.name)?.controller_step_times(&hover, &qd, rounds);
    let (controller_step, controller_step_f32) = (steps.f64, steps.f32);
    let navigation_f64 = skyarm_sim::sensors::navigation_times::<f64, { skyarm_sim::sensors::HISTORY }>(rounds);
    let navigation_f32 = skyarm_sim::sensors::navigation_times::<f32, 16>(rounds);
    let mut plant = PlantStep::new(&model, &hover[0], 380.0);
    let sim_step = time(rounds, states, |_| {
        black_box(plant.step(1e-3));
    });
    let batched = super::batched::bench(info, &q, &qd, rounds);
    let fused = super::fused::bench(info, &q, &qd, rounds);
    let (stats, _) = super::codegen::stats(&model);
    let ghz = cpu_ghz();
    Ok(Report {
        cpu_ghz: ghz,
        ops_per_ns: ops_rate(&stats, &g64, 1.0),
        ops_per_cycle: ghz.map(|ghz| ops_rate(&stats, &g64, ghz)),
        scalar_peak_ops_per_cycle: 2.0,
        model: info.name.to_string(),
        nq: info.nq,
        nu: info.nu,
        states,
        rounds,
        generated_f64: g64,
        generated_f32: g32,
        numeric: num,
        speedup_f64: speedup,
        controller_step,
        controller_step_f32,
        controller_step_saturated: steps.saturated,
        controller_step_saturated_fraction: steps.saturated_fraction,
        controller_step_velocity_observer: steps.velocity_observer,
        controller_step_smooth: steps.smooth,
        controller_step_smooth_velocity_observer: steps.smooth_velocity_observer,
        controller_step_flight: steps.flight.as_ref().ok().map(|f| f.0),
        controller_step_flight_bounded_fraction: steps.flight.as_ref().ok().map(|f| f.1),
        controller_step_flight_error: steps.flight.as_ref().err().cloned(),
        navigation_f64,
        navigation_f32,
        controller_step_and_fix: controller_step + navigation_f64.fix,
        controller_step_flight_and_fix: steps.flight.as_ref().ok().map(|f| f.0 + navigation_f64.fix),
        sim_step,
        codegen_ms: stats.generation_ms,
        ops: stats.quantities.iter().map(|q| (q.quantity.clone(), serde_json::json!({"before": q.before, "after": q.after}))).collect(),
        batched_note: batched.is_none().then_some("this binary has no batched kernels: cargo build --release --features batched"),
        batched_isa: batched.as_ref().map(|b| b.batched_isa),
        batched_f64: batched.as_ref().and_then(|b| b.batched_f64.clone()),
        batched_f32: batched.as_ref().and_then(|b| b.batched_f32.clone()),
        batched_all: batched.map(|b| b.batched_all).unwrap_or_default(),
        fused,
    })
}

pub fn render(r: &Report) -> String {
    let mut out =
        format!("{} (nq = {}, nu = {}): ns per call, median of {} rounds over {} states\n", r.model, r.nq, r.nu, r.rounds, r.states);
    out += &format!("{:<6} {:>12} {:>12} {:>12} {:>9}\n", "", "generated64", "generated32", "numeric", "speedup");
    let rows = [
        ("M", r.generated_f64.M, r.generated_f32.M, r.numeric.M),
        ("c", r.generated_f64.c, r.generated_f32.c, r.numeric.c),
        ("g", r.generated_f64.g, r.generated_f32.g, r.numeric.g),
        ("nle", r.generated_f64.nle, r.generated_f32.nle, r.numeric.nle),
        ("J", r.generated_f64.J, r.generated_f32.J, r.numeric.J),
        ("Jdot", r.generated_f64.Jdot, r.generated_f32.Jdot, r.numeric.Jdot),
        ("Gw", r.generated_f64.Gw, r.generated_f32.Gw, r.numeric.Gw),
        ("all", r.generated_f64.all, r.generated_f32.all, r.numeric.all),
    ];
    for (name, a, b, c) in rows {
        out += &format!("{name:<6} {a:>12.1} {b:>12.1} {c:>12.1} {:>8.1}x\n", c / a);
    }
    let derivatives = [
        ("dtau", r.generated_f64.rnea_derivatives, r.generated_f32.rnea_derivatives, r.numeric.rnea_derivatives),
        (
            "dqdd",
            r.generated_f64.forward_dynamics_derivatives,
            r.generated_f32.forward_dynamics_derivatives,
            r.numeric.forward_dynamics_derivatives,
        ),
        ("A, B", r.generated_f64.linearize, r.generated_f32.linearize, r.numeric.linearize),
    ];
    for (name, a, b, c) in derivatives {
        if let (Some(a), Some(b), Some(c)) = (a, b, c) {
            out += &format!("{name:<6} {a:>12.1} {b:>12.1} {c:>12.1} {:>8.1}x\n", c / a);
        }
    }
    out += &format!(
        "controller step {:.0} ns (f32: {:.0} ns), simulation step (RK4) {:.0} ns, code generation {:.1} ms\n",
        r.controller_step, r.controller_step_f32, r.sim_step, r.codegen_ms
    );
    out += &format!(
        "controller step asked past the rotors {:.0} ns (the acceleration bounded in {:.0} % of the steps); with the velocity observer {:.0} ns\n",
        r.controller_step_saturated,
        100.0 * r.controller_step_saturated_fraction,
        r.controller_step_velocity_observer
    );
    out += &format!(
        "controller step along a smooth path {:.0} ns (with the velocity observer {:.0} ns)\n",
        r.controller_step_smooth, r.controller_step_smooth_velocity_observer
    );
    out += &match (r.controller_step_flight, r.controller_step_flight_bounded_fraction, &r.controller_step_flight_error) {
        (Some(t), Some(f), _) => {
            format!(
                "controller step along a closed-loop flight {t:.0} ns (the acceleration bounded in {:.0} % of the steps), plus a fix {:.0} ns\n",
                100.0 * f,
                r.controller_step_flight_and_fix.unwrap_or(f64::NAN)
            )
        }
        (_, _, e) => format!("controller step along a closed-loop flight: not flown ({})\n", e.as_deref().unwrap_or("?")),
    };
    out += &format!(
        "navigation filter: IMU sample {:.0} ns, fix 5 samples late {:.0} ns (f32: {:.0}, {:.0} ns); controller step plus a fix {:.0} ns\n",
        r.navigation_f64.propagate, r.navigation_f64.fix, r.navigation_f32.propagate, r.navigation_f32.fix, r.controller_step_and_fix
    );
    if r.batched_all.is_empty() {
        out += &format!("batched kernels: {}\n", r.batched_note.unwrap_or("none"));
    }
    for b in &r.batched_all {
        out += &format!(
            "batched {} x{:<2} {:<8} ns per state: all {:.1} ({:.2}x), M {:.1} ({:.2}x), nle {:.1} ({:.2}x), J {:.1} ({:.2}x)\n",
            b.precision, b.lanes, b.isa, b.all, b.speedup.all, b.M, b.speedup.M, b.nle, b.speedup.nle, b.J, b.speedup.J
        );
    }
    match &r.fused {
        None => out += "fused kernels: none in this binary (cargo build --release --features fused) or no FMA on this CPU\n",
        Some(f) => {
            let (t, s) = (&f.fused_f64, &f.speedup_f64);
            out += &format!(
                "fused f64 ns per call (portable / fused): M {:.1} ({:.2}x), nle {:.1} ({:.2}x), J {:.1} ({:.2}x), all {:.1} ({:.2}x); f32 all {:.2}x\n",
                t.M, s.M, t.nle, s.nle, t.J, s.J, t.all, s.all, f.speedup_f32.all
            );
        }
    }
    out
}
