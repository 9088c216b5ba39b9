//! The tilt envelope (`skyarm_controller::tilt_envelope`) of every compiled model's
//! `PARAMETERS` and of its spec loaded at run time (`skyarm check`'s) are one number: the two
//! adapters hand the same rotors, bounds and weight to the same search (equal to the last bit).
//! And a shipped platform can tilt a little but not far: inside (0, 0.5) rad.

use skyarm_generated::MODELS;
use skyarm_model::{Robot, Visitor};

struct Envelope;

impl Visitor for Envelope {
    type Output = f64;
    fn visit<M: Robot<NQ, NU>, const NQ: usize, const NU: usize>(self) -> f64 {
        skyarm_controller::tilt_envelope::tilt_envelope(&M::PARAMETERS)
    }
}

#[test]
fn compiled_and_runtime_envelopes_agree() {
    for info in MODELS {
        let compiled = skyarm_generated::visit(info.name, Envelope).unwrap();
        let runtime = skyarm_cli::check::tilt_envelope(&skyarm_sim::compiled_model(info));
        assert_eq!(compiled, runtime, "{}", info.name);
        if info.name.starts_with("tilthex") {
            assert!(compiled > 0.0 && compiled < 0.5, "{}: {compiled}", info.name);
        }
    }
}
