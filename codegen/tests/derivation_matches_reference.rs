//! The derivation, interpreted node by node (before any code is emitted), against the numeric
//! reference on random states of the shipped models and of random specs. Tolerance 1e-11
//! relative in the max norm: both sides are exact formulas in floating point, differing only
//! in operation order (observed ~1e-14; c at high pitch cancels the most).

use skyarm_codegen::derive;
use skyarm_model::Quantity;
use skyarm_spec::Model;
use skyarm_spec::reference::{Reference, allocation};
use skyarm_spec::sample::{Rng, random_state, test_models};

const TOLERANCE: f64 = 1e-11;

fn models() -> Vec<Model> {
    test_models(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../model-spec/models")), 11, &[0, 1, 2, 3, 4, 5], &[0, 2, 5])
}

fn check(name: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{name}: shape");
    let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    let err = got.iter().zip(want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err <= TOLERANCE * scale, "{name}: error {err:e} (scale {scale:e})\n got {got:?}\nwant {want:?}");
}

#[test]
fn every_quantity_matches_the_reference() {
    for model in models() {
        let derivation = derive(&model, true);
        let mut reference = Reference::new(&model);
        let mut rng = Rng::new(model.hash);
        for _ in 0..50 {
            let (q, qd) = random_state(&model, &mut rng, 80f64.to_radians(), 5.0);
            let values = derivation.graph.evaluate(&q, &qd);
            let pose = reference.end_effector(&q);
            for kind in Quantity::ALL {
                let got: Vec<f64> = derivation.quantity(kind).entries.iter().map(|id| values[id.0 as usize]).collect();
                let want = match kind {
                    Quantity::MassMatrix => reference.mass_matrix(&q),
                    Quantity::Coriolis => reference.coriolis(&q, &qd),
                    Quantity::Gravity => reference.gravity(&q),
                    Quantity::Jacobian => reference.jacobian(&q),
                    Quantity::JacobianDot => reference.jacobian_dot(&q, &qd),
                    Quantity::Allocation => {
                        let mut gw = vec![0.0; 6 * model.nu()];
                        allocation(&model, [q[3], q[4], q[5]], &mut gw);
                        gw
                    }
                    Quantity::Position => pose.pos.0.to_vec(),
                    Quantity::Rotation => pose.rot.0.concat(),
                    Quantity::NonlinearEffects => unreachable!("not in evaluate's layout"),
                };
                check(&format!("{} {}", model.name, kind.symbol()), &got, &want);
            }
            let fused: Vec<f64> = derivation.fused_nonlinear_effects.entries.iter().map(|id| values[id.0 as usize]).collect();
            let bias: Vec<f64> = reference.coriolis(&q, &qd).iter().zip(reference.gravity(&q)).map(|(c, g)| c + g).collect();
            check(&format!("{} nle", model.name), &fused, &bias);
        }
    }
}
