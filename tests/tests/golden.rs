//! The golden values: `tests/golden/` holds a spec that exercises every convention
//! (rotated mount and tool, a prismatic joint, full inertia tensors, a phased star), four
//! states and what an independent rigid-body library computes there. The numeric reference
//! must agree to round-off: 1e-12 relative in the max norm of each quantity (the worst seen
//! is ~1e-13, in `c` at pitch 1.35 where RNEA(qd) - RNEA(0) cancels).

use skyarm_cli::{eval::evaluate_reference, states::read_states};
use skyarm_spec::reference::Reference;
use skyarm_tests::{flatten, relative_error, workspace_root};

const ROUND_OFF: f64 = 1e-12;

#[test]
fn numeric_reference_matches_the_independent_library() {
    let dir = workspace_root().join("tests/golden");
    let model = skyarm_spec::load(dir.join("golden_arm2.yaml")).unwrap();
    let states = read_states(dir.join("states.json").to_str().unwrap(), model.nq()).unwrap();
    let got = serde_json::to_value(evaluate_reference(&mut Reference::new(&model), &states)).unwrap();
    let want: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).unwrap()).unwrap();
    for (i, expected) in want.as_array().unwrap().iter().enumerate() {
        for (key, value) in expected.as_object().unwrap() {
            let err = relative_error(&flatten(&got[i][key]), &flatten(value));
            assert!(err <= ROUND_OFF, "state {i}, {key}: relative error {err:e}");
        }
    }
}

/// The robot from a URDF against Pinocchio's own URDF parser (`tests/golden/pinocchio_urdf.py`:
/// Pinocchio 4.1's buildModelFromUrdf under the spec's floating base, the propellers locked):
/// M, c, g, nle, J, pe and Re of `tilthex_arm7_urdf` to the same round-off as above. This
/// checks skyarm's URDF reading (rpy origins, axes, inertial frames, fixed and held joints,
/// the base's centre of mass) against an independent implementation of it.
#[test]
fn the_urdf_robot_matches_pinocchios_urdf_parser() {
    let root = workspace_root();
    let model = skyarm_spec::load(root.join("model-spec/models/tilthex_arm7_urdf.yaml")).unwrap();
    let dir = root.join("tests/golden");
    let states = read_states(dir.join("urdf_states.json").to_str().unwrap(), model.nq()).unwrap();
    let got = serde_json::to_value(evaluate_reference(&mut Reference::new(&model), &states)).unwrap();
    let want: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("urdf_expected.json")).unwrap()).unwrap();
    assert_eq!(want.as_array().unwrap().len(), 6);
    for (i, expected) in want.as_array().unwrap().iter().enumerate() {
        for (key, value) in expected.as_object().unwrap() {
            let err = relative_error(&flatten(&got[i][key]), &flatten(value));
            assert!(err <= ROUND_OFF, "state {i}, {key}: relative error {err:e}");
        }
    }
}
