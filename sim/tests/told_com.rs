//! Told the plant's centre-of-mass offset (`controller_knows_com`), the law with the
//! generalized-momentum observer takes the offset's wrench out once: the observer's model
//! holds the offset the law is told (`base_com.rs`'s wrench at the observed acceleration), so
//! its residual is what the law's whole model misses, not the offset again. (Before, the
//! residual was the offset's wrench while the law added it too: twice the moment, and this
//! hover ran off to the error bound within 1 s; the every-error study at k = 3 and 5 lost 68
//! and 87 of 100 trials told the truth against 6 and 42 not told.) Every other effect is off:
//! the plant is the model with its base's mass moved, and the hover holds to 3 um told or not
//! (the bound, 10 um, is a few times that: the loop's residual motion at the integration's
//! round-off).

use skyarm_sim::experiments::setup::{RunOptions, model, run, start_state};
use skyarm_sim::trajectory::Trajectory;
use skyarm_sim::{ControllerConfig, ParameterErrors, Scenario};

fn hover_error(told: bool, seed: u64) -> (f64, [f64; 3]) {
    let p = model("tilthex_arm4").unwrap();
    let q0 = start_state(&p.model, 1.5, &skyarm_sim::experiments::setup::bent_arm(&p.model));
    let (position, rotation) = p.end_effector(&q0);
    let errors = ParameterErrors {
        mass: 0.0,
        length: 0.0,
        inertia: 0.0,
        rotor_frame: 0.0,
        rotor_placement: 0.0,
        rotor_time_constant: 0.0,
        thrust_coefficient: 0.0,
        drag_coefficient: 0.0,
        rotor_axis: 0.0,
        joint_offset: 0.0,
        center_of_mass: 0.06,
        ..ParameterErrors::default()
    };
    let mut controller = ControllerConfig::default();
    controller.momentum_observer.enabled = Some(true);
    let scenario =
        Scenario { seed, parameter_errors: true, uncertainty_k: 1.0, errors, controller_knows_com: told, controller, ..Scenario::ideal() };
    let hold = Trajectory::Translate { position, rotation, offset: [0.0; 3], start: 0.0, duration: 4.0 };
    let r = run(&p, &q0, hold, RunOptions { record_every: 1, ..RunOptions::new(scenario) });
    assert!(r.summary.stop.is_none(), "stopped: {:?}", r.summary.stop);
    let last = r.samples.iter().filter(|s| s.t > 3.0).map(|s| s.position_error).fold(0.0, f64::max);
    (last, r.draw.com_offset)
}

#[test]
fn a_told_centre_of_mass_offset_is_taken_out_once() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    for seed in [1, 2, 3] {
        let (told, com) = hover_error(true, seed);
        let (estimated, _) = hover_error(false, seed);
        eprintln!("seed {seed}: offset {com:?} m; hover error in the last second {told:.2e} m told, {estimated:.2e} m not told");
        assert!(told < 1e-5, "seed {seed}: told {com:?}, the hover is {told:.3e} m off");
    }
}
