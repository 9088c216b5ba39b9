//! Every compiled model (the shipped ones, or those of `$SKYARM_MODELS`: CI adds eight random
//! specs nobody tuned the controller to) flies under the default controller: from hover,
//! the end-effector translates 0.3 m sideways and 0.1 m up in 3 s and holds for 1 s, with
//! every Sec. 4.1 effect on at k = 1. Bound: the paper's 2 cm of position error (Sec. 5.1;
//! the shipped models stay under 1 cm) and no stop of any kind. A random spec whose rotors
//! cannot hold the start state's gravity wrench within their bounds (a random arm hanging
//! far off the centre) is reported and not flown: no controller could; nor one whose hover
//! puts a rotor within 5 % of the mean hover input of a bound (a random URDF robot of CI's
//! seed 2026 hovers with one of seven rotors at exactly `u_min = 0`: that rotor cannot push
//! back one way, and the platform tips within 0.35 s at every k). The shipped models must
//! all be flown.

use skyarm_cli::check::hover_inputs;
use skyarm_generated::MODELS;
use skyarm_sim::Scenario;
use skyarm_sim::experiments::setup::{Plantable, RunOptions, bent_arm, run, start_state};
use skyarm_sim::trajectory::Trajectory;

#[test]
fn every_compiled_model_tracks_a_translation_with_the_defaults() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let (mut failures, mut flown) = (Vec::new(), 0);
    for info in MODELS {
        let model = skyarm_sim::compiled_model(info);
        let plantable = Plantable { compiled: skyarm_sim::registry::find(info.name).unwrap(), model };
        let joints = bent_arm(&plantable.model);
        let q0 = start_state(&plantable.model, 1.5, &joints);
        let Some((hover, 0)) = hover_inputs(&plantable.model, &q0) else {
            assert!(!info.name.starts_with("tilthex"), "{}: a shipped model must hover", info.name);
            eprintln!("{}: the rotors cannot hold the start state within their bounds; not flown", info.name);
            continue;
        };
        let (u_min, u_max) = (plantable.model.u_min, plantable.model.u_max);
        let margin = hover.iter().map(|&u| (u - u_min).min(u_max - u)).fold(f64::INFINITY, f64::min);
        let mean = hover.iter().sum::<f64>() / hover.len() as f64;
        if margin < 0.05 * mean {
            assert!(!info.name.starts_with("tilthex"), "{}: a shipped model must hover with room", info.name);
            eprintln!("{}: a hover input is {margin:.3e} from a bound (mean {mean:.3e}): no room to correct; not flown", info.name);
            continue;
        }
        flown += 1;
        let (position, rotation) = plantable.end_effector(&q0);
        let translate = Trajectory::Translate { position, rotation, offset: [0.3, 0.0, 0.1], start: 0.5, duration: 3.0 };
        let hold = RunOptions::new(Scenario::default());
        let s = run(&plantable, &q0, translate, hold).summary;
        if s.stop.is_some() || s.max_position_error > 0.02 {
            failures.push(format!("{}: stop {:?}, max position error {:.4} m", info.name, s.stop, s.max_position_error));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(2 * flown > MODELS.len(), "only {flown} of {} models could hover at the start", MODELS.len());
}
