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
//! `record` also writes `DIR/navigation.bin`: the readings the navigation filter took in a
//! flight of the same course sensed by the IMU suite (alignment first), `NAV_READINGS` of
//! them, `NAV_WORDS` little-endian words each (`navigation.rs` of the firmware reads them);
//! `compare` replays them through the host's f32 filter (which the firmware must equal bit
//! for bit) and f64 filter, against the base states the firmware printed after each fix.
//!
//! Errors are max-norm relative per quantity, `|a - b|_inf / max(|b|_inf, 1e-9 max_s |b|_inf)`
//! (a quantity is a vector or matrix: the rotor inputs, the generalized forces, each kernel
//! output), maximised over states and quantities.

use std::fmt::Write as _;
use std::path::Path;

use skyarm_controller::navigation::{Fix, Imu, Navigation, NavigationSettings};
use skyarm_controller::{Controller, Desired, Kernels, Output, Robot};
use skyarm_sim::experiments::montecarlo::eight;
use skyarm_sim::experiments::setup::{Plantable, bent_arm, start_state};
use skyarm_sim::flight::Recorder;
use skyarm_sim::sensors::{ImuSuite, Reading};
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
/// The f32 filter against the f64 one on the base's position (m), angles (rad), velocity
/// (m/s) and rates (rad/s), each relative to the larger of its size and 1 (an absolute error
/// for the small angles and rates of hover): the f32 state's round-off, one ulp of values
/// ~1.5 (1.2e-7) per sample, is pulled back at every fix by a gain below one, so it settles
/// near ten samples' worth; the rates carry the gyro sample's own f32 rounding and the
/// bias estimate's. 1e-4 (tilthex_arm4's course measures 8.5e-6).
const ESTIMATOR_TOLERANCE: f64 = 1e-4;
/// Readings of the navigation flight the firmware replays: the 2 s alignment (2,000 IMU
/// samples, 200 fixes) and 1.6 s of flight.
const NAV_READINGS: usize = 4000;
/// A reading: kind (1 IMU, 2 fix), stamp (two words, low first), then the IMU's rate and
/// specific force and a zero, or the fix's position and quaternion, as f32.
const NAV_WORDS: usize = 10;

fn imu_scenario() -> Scenario {
    Scenario {
        imu: Some(skyarm_sim::sensors::ImuConfig::default()),
        motion_capture_rate: 100.0,
        motion_capture_latency: 0.005,
        velocity_filter_cutoff: 20.0,
        ..Scenario::default()
    }
}

/// The readings of the course flown with the IMU suite, encoded for the firmware.
fn record_navigation(p: &Plantable, dir: &Path) -> Result<(), String> {
    let q0 = start_state(&p.model, 1.5, &bent_arm(&p.model));
    let (position, rotation) = p.end_effector(&q0);
    let scenario = imu_scenario();
    let settings = ImuSuite::navigation_settings(&scenario, scenario.imu.as_ref().expect("the IMU suite"));
    if settings != NavigationSettings::default() {
        return Err("the firmware's filter runs NavigationSettings::default(): the suite's settings must be those".into());
    }
    let mut controller = p.controller(Precision::F64);
    let mut sim = Simulation {
        scenario,
        bounds: Default::default(),
        controller: controller.as_mut(),
        model: &p.model,
        trajectory: eight(position, rotation),
        record_every: 1,
        stop_at_bounds: true,
        obstacles: Vec::new(),
        cylinder: (0.0, 0.0),
        plant: None,
    };
    let run = sim.run(&q0);
    let readings: Vec<&Reading> =
        run.readings.iter().filter(|r| matches!(r, Reading::Imu(_) | Reading::Fix(_))).take(NAV_READINGS).collect();
    if readings.len() < NAV_READINGS {
        return Err(format!("the IMU-suite flight has {} readings, fewer than {NAV_READINGS}", readings.len()));
    }
    let mut bytes = Vec::new();
    for reading in readings {
        let (kind, stamp, values): (u32, u64, Vec<f64>) = match reading {
            Reading::Imu(s) => (1, s.stamp_us, s.gyro.iter().chain(&s.accel).copied().chain([0.0]).collect()),
            Reading::Fix(f) => (2, f.stamp_us, f.position.iter().chain(&f.attitude).copied().collect()),
            Reading::Encoders(_) | Reading::Rotors(..) => unreachable!("filtered out"),
        };
        for word in [kind, stamp as u32, (stamp >> 32) as u32] {
            bytes.extend(word.to_le_bytes());
        }
        for v in values {
            bytes.extend((v as f32).to_le_bytes());
        }
    }
    std::fs::write(dir.join("navigation.bin"), bytes).map_err(|e| format!("{}: {e}", dir.display()))
}

/// The navigation readings of `navigation.bin`, in f32.
fn navigation_readings(dir: &Path) -> Result<Vec<NavReading>, String> {
    let bytes = std::fs::read(dir.join("navigation.bin")).map_err(|e| format!("{}: {e}", dir.display()))?;
    let words: Vec<u32> = bytes.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    words
        .chunks_exact(NAV_WORDS)
        .map(|w| {
            let stamp_us = u64::from(w[1]) | (u64::from(w[2]) << 32);
            let f = |k: usize| f32::from_bits(w[3 + k]);
            match w[0] {
                1 => Ok(NavReading::Imu(Imu { stamp_us, gyro: [f(0), f(1), f(2)], accel: [f(3), f(4), f(5)] })),
                2 => Ok(NavReading::Fix(Fix { stamp_us, position: [f(0), f(1), f(2)], attitude: [f(3), f(4), f(5), f(6)] })),
                kind => Err(format!("navigation.bin: unknown reading kind {kind}")),
            }
        })
        .collect()
}

enum NavReading {
    Imu(Imu<f32>),
    Fix(Fix<f32>),
}

/// The base states after each fix of the readings, by the filter in `T`.
fn replay_navigation<T: skyarm_controller::Real>(readings: &[NavReading]) -> Vec<[T; 12]> {
    let mut filter = Box::new(Navigation::<T, 16>::new(NavigationSettings::default()));
    let wide = |x: f32| T::from_f64(f64::from(x));
    let mut out = Vec::new();
    for reading in readings {
        match reading {
            NavReading::Imu(s) => filter.propagate(&Imu { stamp_us: s.stamp_us, gyro: s.gyro.map(wide), accel: s.accel.map(wide) }),
            NavReading::Fix(f) => {
                filter.fix(&Fix { stamp_us: f.stamp_us, position: f.position.map(wide), attitude: f.attitude.map(wide) });
                let (q, qd) = filter.base_state();
                out.push(core::array::from_fn(|k| if k < 6 { q[k] } else { qd[k - 6] }));
            }
        }
    }
    out
}

/// The firmware's base states against the host's: `(mismatched f32 words, f32 against f64)`.
fn compare_navigation(dir: &Path, log: &Log) -> Result<(usize, f64), String> {
    let readings = navigation_readings(dir)?;
    let (single, double) = (replay_navigation::<f32>(&readings), replay_navigation::<f64>(&readings));
    if log.navigation.len() != single.len() {
        return Err(format!("the firmware printed {} navigation states; the readings have {} fixes", log.navigation.len(), single.len()));
    }
    let mut mismatched = 0;
    let mut error = 0.0f64;
    for ((printed, host), wide) in log.navigation.iter().zip(&single).zip(&double) {
        mismatched += printed.iter().zip(host).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
        let got: Vec<f64> = printed.iter().map(|&x| f64::from(x)).collect();
        error = chunk_errors(&got, wide, &[3, 3, 3, 3], &[1.0; 4]).into_iter().fold(error, f64::max);
    }
    Ok((mismatched, error))
}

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
    std::fs::write(dir.join("inputs.bin"), bytes).map_err(|e| format!("{}: {e}", dir.display()))?;
    record_navigation(p, dir)
}

/// What the firmware printed: kernel outputs per state, controller outputs per step, stack.
#[derive(Default)]
struct Log {
    kernels: Vec<Vec<f32>>,
    steps: Vec<(u32, Vec<f32>)>,
    stack: Option<u64>,
    /// The base state after each fix, and the filter's peak stack.
    navigation: Vec<Vec<f32>>,
    navigation_stack: Option<u64>,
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
            Some(&"N") => log.navigation.push(hex_values(&words[1..])?),
            Some(&"NSTACK") => log.navigation_stack = words.get(1).and_then(|w| w.parse().ok()),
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
    let navigation_stack = log.navigation_stack.ok_or("the firmware printed no NSTACK line")?;
    let (mismatched, estimator) = compare_navigation(dir, &log)?;
    let _ = write!(
        json,
        ", \"stack_step_bytes\": {stack}, \"estimator_max_rel_err\": {estimator:.3e}, \"estimator_host_f32_mismatched_words\": {mismatched}, \"stack_estimator_bytes\": {navigation_stack}, \"kernels_tolerance\": {KERNELS_TOLERANCE:e}, \"controller_tolerance\": {CONTROLLER_TOLERANCE:e}, \"estimator_tolerance\": {ESTIMATOR_TOLERANCE:e}}}"
    );
    println!("{json}");
    if mismatched > 0 {
        eprintln!("error: the firmware's filter differs from the host's f32 filter in {mismatched} words");
    }
    Ok(e.kernels <= KERNELS_TOLERANCE && e.controller <= CONTROLLER_TOLERANCE && estimator <= ESTIMATOR_TOLERANCE && mismatched == 0)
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
                "error: the firmware's results are beyond the tolerances (kernels {KERNELS_TOLERANCE:e}, controller {CONTROLLER_TOLERANCE:e}, estimator {ESTIMATOR_TOLERANCE:e}, or the host's f32 filter bit for bit)"
            );
            std::process::ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
