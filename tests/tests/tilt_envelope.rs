//! The tilt envelope (`skyarm_controller::tilt_envelope`) of a compiled model's `PARAMETERS`
//! and of its spec loaded at run time (`skyarm check`'s) are one number: the two adapters
//! hand the same rotors, bounds and weight to the same search (equal to the last bit; the
//! total mass is summed in the same order). And a shipped platform can tilt a little but not
//! far: inside (0, 0.5) rad.

use skyarm_generated::MODELS;
use skyarm_model::Robot;

#[test]
fn compiled_and_runtime_envelopes_agree() {
    let compiled = [
        ("tilthex_arm2", skyarm_controller::tilt_envelope::tilt_envelope(&skyarm_generated::tilthex_arm2::Model::PARAMETERS)),
        ("tilthex_arm4", skyarm_controller::tilt_envelope::tilt_envelope(&skyarm_generated::tilthex_arm4::Model::PARAMETERS)),
    ];
    for (name, theta) in compiled {
        let info = MODELS.iter().find(|m| m.name == name).unwrap();
        let runtime = skyarm_cli::check::tilt_envelope(&skyarm_sim::compiled_model(info));
        assert_eq!(theta, runtime, "{name}");
        assert!(theta > 0.0 && theta < 0.5, "{name}: {theta}");
    }
}
