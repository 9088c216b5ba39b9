//! Experiment I flown with the IMU suite (every Sec. 4.1 error, the base sensed by the IMU
//! and 100 Hz motion capture 5 ms late through the navigation filter).

use skyarm_sim::Scenario;
use skyarm_sim::experiments::paper::{experiment1_course, experiment1_options};
use skyarm_sim::experiments::setup::{configured, fly};
use skyarm_sim::flight::Recorder;
use skyarm_sim::sensors::{FlightStack, ImuConfig, ImuSuite, Reading, TelemetryConfig};

fn imu_scenario() -> Scenario {
    Scenario {
        imu: Some(ImuConfig { rotor_telemetry: Some(TelemetryConfig::default()), ..ImuConfig::default() }),
        motion_capture_rate: 100.0,
        motion_capture_latency: 0.005,
        velocity_filter_cutoff: 20.0,
        ..Scenario::default()
    }
}

/// No part of the flight stack reads the truth (the ESCs' rotor-speed reports on too): every reading the stack took, replayed into
/// a fresh stack that never met the plant, gives the law the very `(q, qd)` of the flight at
/// every control step. The estimate is also close to the truth: the base within 2 mm and
/// 3 mrad of the plant's frame over the whole flight (the fixes' noise is 0.3 mm and 1 mrad;
/// between fixes the filter integrates the IMU for 10 ms).
#[test]
fn the_flight_stack_sees_only_its_readings() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let scenario = imu_scenario();
    let (p, q0, trajectory) = experiment1_course("tilthex_arm2").unwrap();
    let mut options = experiment1_options(&scenario);
    options.record_every = 1;
    let (inner, cylinder) = configured(&p, &options);
    let mut recorder = Recorder { inner, inputs: Vec::new() };
    let run = fly(&p, &q0, trajectory, options, &mut recorder, cylinder);
    assert!(run.summary.stop.is_none(), "experiment I flies with the IMU suite: {:?}", run.summary.stop);
    let config = scenario.imu.clone().unwrap();
    let mut replay = FlightStack::new(ImuSuite::navigation_settings(&scenario, &config), false, scenario.control_period, 20.0);
    let mut steps = 0;
    let (mut worst_position, mut worst_angle) = (0.0f64, 0.0f64);
    for reading in &run.readings {
        replay.read(reading);
        if let Reading::Encoders(_) = reading {
            let (q, qd) = replay.measure();
            let (flown_q, flown_qd, _) = &recorder.inputs[steps];
            assert_eq!((&q, &qd), (flown_q, flown_qd), "control step {steps}");
            let truth = &run.samples[steps].q;
            for k in 0..3 {
                worst_position = worst_position.max((q[k] - truth[k]).abs());
                worst_angle = worst_angle.max((q[3 + k] - truth[3 + k]).abs());
            }
            steps += 1;
        }
    }
    assert_eq!(steps, recorder.inputs.len(), "every control step replayed");
    // The ESCs' reports: one a control step from the second on (at the first the rotors are
    // not yet spinning at the first command), each 4 ms (two steps) after its stamp.
    let reports = run.readings.iter().filter(|r| matches!(r, Reading::Rotors(..))).count();
    assert_eq!(reports, steps - 3, "rotor-speed reports");
    assert!(replay.rotor_speeds.as_ref().is_some_and(|(_, w)| w.len() == 6), "the stack keeps the newest");
    assert!(steps > 6000, "12 s at 500 Hz: {steps}");
    assert!(worst_position < 2e-3 && worst_angle < 3e-3, "estimate against truth: {worst_position} m, {worst_angle} rad");
}
