//! The host side of `embedded/qemu-test.sh`.
//!
//! `record MODEL STEPS DIR`: flies the Monte Carlo course (figure eight, every Sec. 4.1 effect
//! on at k = 1, seed 1) with the f64 controller and writes the first STEPS control steps'
//! inputs, the measured `(q, qd)` and the desired pose, to `DIR/inputs.bin` as little-endian
//! f32 (what the firmware reads), `2 nq + 24` values a step.
//!
//! `compare MODEL DIR LOG [KEY=VALUE ...]`: replays those inputs (widened from f32, so that
//! both sides see the same numbers) through the host's f64 kernels and a fresh f64
//! controller, reads the firmware's f32 outputs from its semihosting LOG, and prints one JSON
//! line with the errors, the extra KEY=VALUE pairs (flash sizes) and the firmware's stack
//! figure; it exits non-zero beyond the tolerances below.
//!
//! Errors are max-norm relative per quantity, `|a - b|_inf / max(|b|_inf, 1e-9 max_s |b|_inf)`
//! (a quantity is a vector or matrix: the rotor inputs, the generalized forces, each kernel
//! output), maximised over states and quantities.

use std::fmt::Write as _;
use std::path::Path;

use skyarm_controller::{Controller, Desired, Kernels, Output, Robot};
use skyarm_sim::experiments::montecarlo::eight;
use skyarm_sim::experiments::setup::{Plantable, bent_arm, start_state};
use skyarm_sim::flight::Recorder;
use skyarm_sim::{Precision, Scenario, Simulation};

/// States whose kernels the firmware evaluates (the first ones of the recording).
const KERNEL_STATES: usize = 16;

/// f32 against f64, relative to the quantity's size (f32's unit round-off is 6e-8).
/// Kernels: each entry is a straight-line sum of a few hundred rounded products, whose errors
/// add like a random walk (~20 ulp), and the entries of `M` and `c` cancel to ~1/10 of the
/// largest: 1e-5 (tilthex_arm4 measures 3e-7). Controller: the same kernels through eq. 8's
/// `M u_q` and the allocation's 6 x 6 solve (cond(G_w G_w^T) ~ 10 for these tilts), the
/// Gram-matrix inverse (cond(J J^T) up to ~30 near hover) and the observer and rotor lead,
/// stable filters whose round-off does not grow over the steps: 1e-4 (measured 4e-6).
const KERNELS_TOLERANCE: f64 = 1e-5;
const CONTROLLER_TOLERANCE: f64 = 1e-4;

fn record(p: &Plantable, steps: usize, dir: &Path) -> Result<(), String> {
    let q0 = start_state(&p.model, 1.5, &bent_arm(&p.model));
    let (position, rotation) = p.end_effector(&q0);
    let mut recorder = Recorder { inner: p.controller(Precision::F64), inputs: Vec::new() };
    let mut sim = Simulation {
        scenario: Scenario::default(),
        bounds: Default::default(),
        controller: &mut recorder,
        model: &p.model,
        trajectory: eight(position, rotation),
        record_every: 0,
        stop_at_bounds: true,
        obstacles: Vec::new(),
        cylinder: (0.0, 0.0),
        plant: None,
    };
    let run = sim.run(&q0);
    if let Some((t, why)) = &run.summary.stop {
        return Err(format!("the recorded flight stopped at {t} s: {why:?}"));
    }
    if recorder.inputs.len() < steps {
        return Err(format!("the flight has {} control steps, fewer than {steps}", recorder.inputs.len()));
    }
    let mut bytes = Vec::new();
    for (q, qd, d) in &recorder.inputs[..steps] {
        for x in q.iter().chain(qd).copied().chain(d.to_array()) {
            bytes.extend((x as f32).to_le_bytes());
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    std::fs::write(dir.join("inputs.bin"), bytes).map_err(|e| format!("{}: {e}", dir.display()))
}

/// What the firmware printed: kernel outputs per state, controller outputs per step, stack.
#[derive(Default)]
struct Log {
    kernels: Vec<Vec<f32>>,
    steps: Vec<(u32, Vec<f32>)>,
    stack: Option<u64>,
}

fn hex_values(words: &[&str]) -> Result<Vec<f32>, String> {
    words.iter().map(|w| u32::from_str_radix(w, 16).map(f32::from_bits).map_err(|e| format!("bad word {w:?}: {e}"))).collect()
}

fn read_log(path: &Path) -> Result<Log, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut log = Log::default();
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first() {
            Some(&"K") => log.kernels.push(hex_values(&words[1..])?),
            Some(&"S") if words.len() > 1 => {
                let status = words[1].parse().map_err(|e| format!("bad status in {line:?}: {e}"))?;
                log.steps.push((status, hex_values(&words[2..])?));
            }
            Some(&"STACK") => log.stack = words.get(1).and_then(|w| w.parse().ok()),
            _ => {}
        }
    }
    Ok(log)
}

/// Max-norm relative error of each chunk of `got` (sizes `shape`) against `want`'s.
fn chunk_errors(got: &[f64], want: &[f64], shape: &[usize], floor: &[f64]) -> Vec<f64> {
    let mut at = 0;
    shape
        .iter()
        .zip(floor)
        .map(|(&n, &floor)| {
            let (a, b) = (&got[at..at + n], &want[at..at + n]);
            at += n;
            let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(floor);
            a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
        })
        .collect()
}

struct Compare<'a> {
    inputs: &'a [f32],
    log: &'a Log,
}

struct Errors {
    steps: usize,
    kernels: f64,
    controller: f64,
    /// The firmware's f32 against the host's f32 (the same code on another CPU).
    host_f32: f64,
}

fn quantities<T: Copy + Into<f64>, const NQ: usize, const NU: usize>(k: &skyarm_model::Quantities<T, NQ, NU>) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    v.extend(k.mass_matrix.iter().flatten().map(|&x| x.into()));
    v.extend(k.coriolis.iter().map(|&x| x.into()));
    v.extend(k.gravity.iter().map(|&x| x.into()));
    v.extend(k.jacobian.iter().flatten().map(|&x| x.into()));
    v.extend(k.jacobian_dot.iter().flatten().map(|&x| x.into()));
    v.extend(k.allocation.iter().flatten().map(|&x| x.into()));
    v.extend(k.position.iter().map(|&x| x.into()));
    v.extend(k.rotation.iter().flatten().map(|&x| x.into()));
    v
}

impl skyarm_model::Visitor for Compare<'_> {
    type Output = Result<Errors, String>;
    fn visit<M: Robot<NQ, NU>, const NQ: usize, const NU: usize>(self) -> Result<Errors, String> {
        let per_step = 2 * NQ + 24;
        let steps = self.inputs.len() / per_step;
        let state = |s: usize| -> ([f64; NQ], [f64; NQ], Desired) {
            let x = &self.inputs[s * per_step..(s + 1) * per_step];
            let q = core::array::from_fn(|k| f64::from(x[k]));
            let qd = core::array::from_fn(|k| f64::from(x[NQ + k]));
            let desired = Desired::from_array(&core::array::from_fn(|k| f64::from(x[2 * NQ + k])));
            (q, qd, desired)
        };
        let narrow = |x: &[f64; NQ]| x.map(|v| v as f32);
        let shape = skyarm_model::Quantity::ALL.map(|q| q.entries(NQ, NU));
        if self.log.kernels.len() != KERNEL_STATES.min(steps) || self.log.steps.len() != steps {
            return Err(format!(
                "the firmware printed {} kernel states and {} steps; expected {} and {steps}",
                self.log.kernels.len(),
                self.log.steps.len(),
                KERNEL_STATES.min(steps)
            ));
        }
        let mut kernels = 0.0f64;
        for (s, printed) in self.log.kernels.iter().enumerate() {
            let (q, qd, _) = state(s);
            let want = quantities(&<M as Kernels<f64, NQ, NU>>::evaluate(&q, &qd));
            let got: Vec<f64> = printed.iter().map(|&x| f64::from(x)).collect();
            if got.len() != want.len() {
                return Err(format!("kernel state {s}: {} values, expected {}", got.len(), want.len()));
            }
            kernels = chunk_errors(&got, &want, &shape, &[f64::MIN_POSITIVE; 8]).into_iter().fold(kernels, f64::max);
        }
        // Host f64 and host f32 on the same inputs.
        let mut c64 = Controller::<M, f64, NQ, NU>::default();
        let mut c32 = Controller::<M, f32, NQ, NU>::default();
        let (mut o64, mut o32) = (Output::default(), Output::default());
        let mut rows: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = Vec::new();
        for (s, (status, printed)) in self.log.steps.iter().enumerate() {
            let (q, qd, desired) = state(s);
            let ok64 = c64.step(&q, &qd, &desired, &mut o64).is_ok();
            let ok32 = c32.step(&narrow(&q), &narrow(&qd), &desired.cast(), &mut o32).is_ok();
            if !ok64 || !ok32 || *status != 0 {
                return Err(format!("step {s}: a controller refused it (host f64 {ok64}, host f32 {ok32}, firmware status {status})"));
            }
            let want: Vec<f64> = o64.rotors.iter().chain(&o64.tau).copied().collect();
            let host32: Vec<f64> = o32.rotors.iter().chain(&o32.tau).map(|&x| f64::from(x)).collect();
            let got: Vec<f64> = printed.iter().map(|&x| f64::from(x)).collect();
            if got.len() != want.len() {
                return Err(format!("step {s}: {} values, expected {}", got.len(), want.len()));
            }
            rows.push((got, want, host32));
        }
        let max_norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let floors = [
            1e-9 * rows.iter().map(|r| max_norm(&r.1[..NU])).fold(0.0, f64::max),
            1e-9 * rows.iter().map(|r| max_norm(&r.1[NU..])).fold(0.0, f64::max),
        ];
        let (mut controller, mut host_f32) = (0.0f64, 0.0f64);
        for (got, want, host32) in &rows {
            controller = chunk_errors(got, want, &[NU, NQ], &floors).into_iter().fold(controller, f64::max);
            host_f32 = chunk_errors(got, host32, &[NU, NQ], &floors).into_iter().fold(host_f32, f64::max);
        }
        Ok(Errors { steps, kernels, controller, host_f32 })
    }
}

fn compare(p: &Plantable, dir: &Path, log_path: &Path, extra: &[String]) -> Result<bool, String> {
    let bytes = std::fs::read(dir.join("inputs.bin")).map_err(|e| format!("{}: {e}", dir.display()))?;
    let inputs: Vec<f32> = bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    let log = read_log(log_path)?;
    let e = skyarm_generated::visit(p.info().name, Compare { inputs: &inputs, log: &log }).ok_or("model not compiled in")??;
    let mut json = format!(
        "{{\"model\": \"{}\", \"steps\": {}, \"kernels_max_rel_err\": {:.3e}, \"controller_max_rel_err\": {:.3e}, \"host_f32_max_rel_err\": {:.3e}",
        p.info().name,
        e.steps,
        e.kernels,
        e.controller,
        e.host_f32
    );
    for pair in extra {
        let (key, value) = pair.split_once('=').ok_or_else(|| format!("{pair:?} is not KEY=VALUE"))?;
        let _ = write!(json, ", \"{key}\": {value}");
    }
    let stack = log.stack.ok_or("the firmware printed no STACK line")?;
    let _ = write!(
        json,
        ", \"stack_step_bytes\": {stack}, \"kernels_tolerance\": {KERNELS_TOLERANCE:e}, \"controller_tolerance\": {CONTROLLER_TOLERANCE:e}}}"
    );
    println!("{json}");
    Ok(e.kernels <= KERNELS_TOLERANCE && e.controller <= CONTROLLER_TOLERANCE)
}

fn main() -> std::process::ExitCode {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["record", model, steps, dir] => steps
            .parse::<usize>()
            .map_err(|e| format!("STEPS {steps:?}: {e}"))
            .and_then(|n| record(&skyarm_sim::experiments::setup::model(model)?, n, Path::new(dir)))
            .map(|()| true),
        ["compare", model, dir, log, extra @ ..] => {
            let extra: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
            skyarm_sim::experiments::setup::model(model).and_then(|p| compare(&p, Path::new(dir), Path::new(log), &extra))
        }
        _ => Err("usage: firmware_io record MODEL STEPS DIR | compare MODEL DIR LOG [KEY=VALUE ...]".into()),
    };
    match result {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => {
            eprintln!(
                "error: the firmware's results are beyond the tolerances (kernels {KERNELS_TOLERANCE:e}, controller {CONTROLLER_TOLERANCE:e})"
            );
            std::process::ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
