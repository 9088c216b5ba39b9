//! What the controller and the simulator do when things go wrong: every fault is detected,
//! reported with what happened and when, and the run goes on or stops cleanly.

use skyarm_controller::{ControlFault, Desired, Settings};
use skyarm_sim::Precision;
use skyarm_sim::experiments::montecarlo::{Study, run_study};
use skyarm_sim::experiments::setup::{RunOptions, model, run, start_state};
use skyarm_sim::trajectory::Trajectory;
use skyarm_sim::{Scenario, Stop};

fn hold(position: [f64; 3], rotation: [[f64; 3]; 3], seconds: f64) -> Trajectory {
    Trajectory::Translate { position, rotation, offset: [0.0; 3], start: 0.0, duration: seconds }
}

#[test]
fn non_finite_measurements_are_refused_and_the_run_goes_on() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let p = model("tilthex_arm2").unwrap();
    let q0 = start_state(&p.model, 1.5, &[0.0, 0.3]);
    let mut c = p.controller(Precision::F64);
    let (pos, rot) = c.end_effector(&q0);
    let desired = Desired::at_rest(pos, rot);
    let mut bad = q0.clone();
    bad[4] = f64::NAN;
    assert_eq!(c.step(&bad, &[0.0; 8], &desired), Err(ControlFault::NonFiniteMeasurement("q", 4)));
    // In closed loop: 40 ms of NaN sensors; the controller holds its last command.
    let scenario = Scenario { sensor_dropouts: vec![[1.0, 1.04]], ..Scenario::default() };
    let r = run(&p, &q0, hold(pos, rot, 3.0), RunOptions::new(scenario));
    assert!(r.summary.stop.is_none(), "stopped: {:?}", r.summary.stop);
    assert_eq!(r.summary.rejected_measurements, 21, "control steps in [1.0, 1.04] at 500 Hz");
    assert!((r.summary.first_rejected_measurement.unwrap() - 1.0).abs() < 1e-9);
    assert!(r.summary.max_position_error < 0.05, "recovered: {}", r.summary.max_position_error);
}

#[test]
fn a_desired_pose_out_of_reach_stops_at_the_error_bound() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let p = model("tilthex_arm2").unwrap();
    let q0 = start_state(&p.model, 1.5, &[0.0, 0.3]);
    let (pos, rot) = p.end_effector(&q0);
    let far = Trajectory::Translate { position: pos, rotation: rot, offset: [500.0, 0.0, 0.0], start: 0.5, duration: 1.0 };
    let r = run(&p, &q0, far, RunOptions::new(Scenario::default()));
    let (t, why) = r.summary.stop.clone().expect("must stop");
    assert!(matches!(why, Stop::PositionErrorBound | Stop::SaturationBound | Stop::TiltBound), "{why:?}");
    assert!(t > 0.5 && t < 2.0, "stopped at {t}");
}

#[test]
fn approaching_the_euler_singularity_is_flagged_then_refused() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let p = model("tilthex_arm4").unwrap();
    let mut c = p.controller(Precision::F64);
    let mut at = |pitch_deg: f64| {
        let mut q = start_state(&p.model, 1.5, &[0.0, 0.3, 0.0, 0.0]);
        q[4] = pitch_deg.to_radians();
        let (pos, rot) = c.end_effector(&q);
        let desired = Desired::at_rest(pos, rot);
        c.step(&q, &[0.0; 10], &desired)
    };
    let level = at(10.0).unwrap();
    assert!(!level.near_singularity);
    let steep = at(86.0).unwrap();
    assert!(steep.near_singularity, "86 deg must be flagged");
    assert!(steep.rotors.iter().chain(&steep.joints).all(|x| x.is_finite()), "finite commands near the singularity");
    match at(89.99) {
        // Reported in single precision: 1e-6 rad is its rounding of 1.57 rad.
        Err(ControlFault::EulerSingularity { pitch, cos }) => assert!((pitch as f64 - 89.99f64.to_radians()).abs() < 1e-6 && cos < 1e-3),
        other => panic!("expected a refusal at the singularity, got {other:?}"),
    }
}

#[test]
fn permanently_saturated_rotors_stop_the_run_with_the_reason() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    // A platform four times heavier than its model: hover needs ~4 x 1.4e5 (rad/s)^2 per
    // rotor against the compiled-in bound of 4.77e5, so the rotors cannot carry it.
    let p = model("tilthex_arm2").unwrap();
    let mut heavy = p.model.clone();
    heavy.base_mass *= 4.0;
    let q0 = start_state(&p.model, 1.5, &[0.0, 0.3]);
    let (pos, rot) = p.end_effector(&q0);
    let options = RunOptions { plant: Some(heavy), ..RunOptions::new(Scenario::default()) };
    let r = run(&p, &q0, hold(pos, rot, 5.0), options);
    let (_, why) = r.summary.stop.clone().expect("must stop");
    assert!(matches!(why, Stop::SaturationBound | Stop::PositionErrorBound | Stop::TiltBound), "{why:?}");
    assert!(r.summary.rotor_clamps > 0);
}

#[test]
fn a_study_at_extreme_uncertainty_completes_and_counts_its_failures() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let dir = std::env::temp_dir().join(format!("skyarm-k50-{}", std::process::id()));
    let study = Study { trials: 6, conditions: vec![50.0], threads: 2, ..Study::default() };
    let summary = run_study(&study, &dir, false).unwrap();
    let c = &summary.conditions[0];
    assert_eq!(c.trials, 6);
    assert!(c.unstable > 0, "k = 50 should break something");
    assert_eq!(c.reasons.iter().map(|(_, n)| n).sum::<usize>(), c.unstable);
    for f in ["summary.json", "trials.csv", "fig7.png"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_same_seed_gives_the_same_numbers_on_any_thread_count() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let dir = std::env::temp_dir().join(format!("skyarm-threads-{}", std::process::id()));
    let one = run_study(&Study { trials: 3, conditions: vec![1.0, 5.0], threads: 1, ..Study::default() }, &dir.join("1"), false).unwrap();
    let two = run_study(&Study { trials: 3, conditions: vec![1.0, 5.0], threads: 2, ..Study::default() }, &dir.join("2"), false).unwrap();
    let key = |s: &skyarm_sim::experiments::montecarlo::Summary| serde_json::to_string(&s.conditions).unwrap();
    assert_eq!(key(&one), key(&two));
    let csv = |d: &str| std::fs::read_to_string(dir.join(d).join("trials.csv")).unwrap();
    assert_eq!(csv("1"), csv("2"));
    let _ = std::fs::remove_dir_all(dir);
}

/// `skyarm montecarlo --replay` must fly the study's own plant: the replayed trial's errors
/// and stop are the study's row for it, to the digits `trials.csv` keeps (recording every
/// step changes nothing the plant or controller sees).
#[test]
fn a_replayed_trial_is_the_trial_of_the_study() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let dir = std::env::temp_dir().join(format!("skyarm-replay-{}", std::process::id()));
    let study = Study { trials: 3, conditions: vec![10.0], ..Study::default() };
    run_study(&study, &dir, false).unwrap();
    let rows = std::fs::read_to_string(dir.join("trials.csv")).unwrap();
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let values: Vec<&str> = rows.lines().nth(3).unwrap().split(',').collect();
    let row = |name: &str| values[header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("column {name}"))];
    assert_eq!((row("k"), row("trial")), ("10", "2"));
    let replayed = skyarm_sim::experiments::montecarlo::replay(&study, 2, &dir).unwrap();
    let (path, summary, _) = &replayed[0];
    assert_eq!(format!("{:.6e}", summary.rms_position_error), row("rms_position_error_m"));
    assert_eq!(format!("{:.6e}", summary.max_position_error), row("max_position_error_m"));
    assert_eq!(summary.rotor_clamps.to_string(), row("rotor_clamps"));
    assert_eq!(summary.stop.as_ref().map_or("stable", |(_, why)| why.label()), row("reason"));
    let lines = std::fs::read_to_string(path.join("timeseries.csv")).unwrap().lines().count();
    assert_eq!(lines, 1 + 8501, "a header and every control step of the 17 s eight at 500 Hz");
    let record = skyarm_sim::experiments::record::RunRecord::read(path).unwrap();
    assert_eq!((record.model.as_str(), record.k), ("tilthex_arm4", 10.0));
    assert_eq!(record.stop.as_ref().map_or("stable", |s| s.reason.as_str()), row("reason"));
    let _ = std::fs::remove_dir_all(dir);
}

/// Experiment III's failures at k = 10 are bodies far lighter in rotation than the model: the
/// base rotating while the arm turns back under it is a self-motion whose loop gain grows
/// by the inverse of the inertia fraction. With every other effect of Sec. 4.1 on, the
/// rotor lead and K_N = 16 with the velocity observer (the default before 2026-12-22) fly a
/// base with 8 % of its modelled inertia along the figure eight at the noise floor (k = 0
/// trials: 1 mm at worst, so 2 mm) without touching a rotor bound; the same controller
/// without the lead (the paper's inner loop ignores the rotors' lag) tracks ten times worse:
/// its rotors chatter against their bounds, or, with the joint acceleration bounded by them
/// (the default), the flight is lost. The momentum observer at the same bandwidth (the
/// default) is the less robust of the two to a base this light: a first-order estimate fed
/// back through the model's inertia passes more of a fast acceleration than the velocity
/// observer's second-order one (docs/simulation.md, "What limits experiment III"); it still
/// flies the figure eight, with its rotors touching their bounds.
#[test]
fn a_base_far_lighter_than_the_model_flies_with_the_rotor_lead() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let p = model("tilthex_arm4").unwrap();
    let mut light = p.model.clone();
    light.base_inertia = skyarm_spec::linalg::Mat3(p.model.base_inertia.0.map(|row| row.map(|x| 0.08 * x)));
    let q0 = start_state(&p.model, 1.5, &[0.0, 0.3, 0.0, 0.0]);
    let (pos, rot) = p.end_effector(&q0);
    let fly = |configure: Option<fn(&mut Settings)>| {
        let scenario = Scenario { parameter_errors: false, ..Scenario::default() };
        let options = RunOptions { plant: Some(light.clone()), configure, ..RunOptions::new(scenario) };
        run(&p, &q0, skyarm_sim::experiments::montecarlo::eight(pos, rot), options).summary
    };
    let shipped = fly(None);
    assert!(shipped.stop.is_none(), "with the momentum observer: {:?}", shipped.stop);
    assert!(shipped.rotor_clamps > 0, "with the momentum observer: {shipped:?}");
    let lead = fly(Some(velocity_observer));
    assert!(lead.stop.is_none(), "with the lead: {:?}", lead.stop);
    assert_eq!(lead.rotor_clamps, 0, "with the lead: {lead:?}");
    assert!(lead.max_position_error < 2e-3, "with the lead: {} m", lead.max_position_error);
    let lag = fly(Some(|c: &mut Settings| {
        velocity_observer(c);
        c.rotor_lead = None;
    }));
    assert!(lag.rotor_clamps > 100 || lag.stop.is_some(), "without the lead: {lag:?}");
    assert!(lag.max_position_error > 10.0 * lead.max_position_error, "without the lead: {lag:?}");
}

/// A command far beyond the rotors (the end effector asked 0.3 m sideways at once), the joint
/// acceleration not bounded by them: the plain clamp of six rotors leaves every axis of the
/// wrench short, desaturation only the lateral force, and the report says by how much
/// (`Report::unallocated`). Thrust, roll, pitch and yaw within 1e-9 of the largest shortfall:
/// two 6 x 6 solves' round-off. With the acceleration bounded (the default) nothing is left
/// unallocated: the acceleration itself was moved (`Report::bounded`), to within the QP's
/// round-off (1e-9 N of the weight's 23 N).
#[test]
fn desaturation_gives_up_the_lateral_force_and_reports_it() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let p = model("tilthex_arm4").unwrap();
    let q0 = start_state(&p.model, 1.5, &[0.0, 0.3, 0.0, 0.0]);
    let qd = vec![0.0; q0.len()];
    let mut c = p.controller(Precision::F64);
    let (mut pos, rot) = c.end_effector(&q0);
    pos[0] += 0.3;
    let desired = Desired::at_rest(pos, rot);
    let bounded = c.step(&q0, &qd, &desired).unwrap();
    assert!(bounded.bounded && bounded.clamped == 0, "{bounded:?}");
    assert!(bounded.unallocated.iter().all(|x| x.abs() < 1e-9), "{:?}", bounded.unallocated);
    let mut settings = *c.settings();
    settings.bounded_acceleration = None;
    let mut c = p.controller(Precision::F64);
    c.set_settings(settings);
    let clamped = c.step(&q0, &qd, &desired).unwrap();
    let largest = |w: &[f64]| w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(clamped.clamped > 0 && largest(&clamped.unallocated[2..]) > 1e-3 * largest(&clamped.unallocated));
    let mut settings = *c.settings();
    settings.desaturation = Some(skyarm_controller::Desaturation::default());
    let mut c = p.controller(Precision::F64);
    c.set_settings(settings);
    let scaled = c.step(&q0, &qd, &desired).unwrap();
    let short = largest(&scaled.unallocated);
    assert!(scaled.clamped > 0 && short > 1.0, "{:?}", scaled.unallocated);
    assert!(largest(&scaled.unallocated[2..]) < 1e-9 * short, "{:?}", scaled.unallocated);
}

/// The velocity observer in place of the momentum observer (the default before 2026-12-22).
fn velocity_observer(c: &mut Settings) {
    c.momentum_observer = None;
    c.observer = Some(skyarm_controller::observer::Observer::default());
}
