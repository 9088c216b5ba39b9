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
                    Quantity::NonlinearEffects
                    | Quantity::InverseDynamicsPosition
                    | Quantity::InverseDynamicsVelocity
                    | Quantity::AllocationDerivative => unreachable!("not in evaluate's layout"),
                };
                check(&format!("{} {}", model.name, kind.symbol()), &got, &want);
            }
            let fused: Vec<f64> = derivation.fused_nonlinear_effects.entries.iter().map(|id| values[id.0 as usize]).collect();
            let bias: Vec<f64> = reference.coriolis(&q, &qd).iter().zip(reference.gravity(&q)).map(|(c, g)| c + g).collect();
            check(&format!("{} nle", model.name), &fused, &bias);
        }
    }
}

/// The derivative kernels' symbolic parts, interpreted at random `(q, qd, qdd)`, against the
/// reference's dual-number derivatives (`dtau_dq`, `dtau_dqd`) and central differences of
/// its `G_w` (`dG_w / d eta`, step 1e-4: truncation ~1e-9 of an entry of order 1, the
/// bound 1e-7). The same bound as above for the dual numbers: both exact to round-off.
#[test]
fn the_derivative_parts_match_the_reference() {
    for model in models() {
        let derivation = derive(&model, true);
        let d = derivation.derivatives.as_ref().expect("asked for");
        let reference = Reference::new(&model);
        let (nq, nu) = (model.nq(), model.nu());
        let mut rng = Rng::new(model.hash ^ 0xdd);
        for _ in 0..20 {
            let (q, qd) = random_state(&model, &mut rng, 80f64.to_radians(), 5.0);
            let qdd: Vec<f64> = (0..nq).map(|_| rng.range(-5.0, 5.0)).collect();
            let values = derivation.graph.evaluate_accelerated(&q, &qd, &qdd);
            let of = |entries: &[skyarm_codegen::expr::Id]| entries.iter().map(|id| values[id.0 as usize]).collect::<Vec<f64>>();
            let want = reference.inverse_dynamics_derivatives(&q, &qd, &qdd);
            check(&format!("{} dtau_dq", model.name), &of(&d.dtau_dq.entries), &want.dtau_dq);
            check(&format!("{} dtau_dqd", model.name), &of(&d.dtau_dqd.entries), &want.dtau_dqd);
            let h = 1e-4;
            let mut dgw = Vec::with_capacity(18 * nu);
            for j in 0..3 {
                let at = |s: f64| {
                    let mut eta = [q[3], q[4], q[5]];
                    eta[j] += s * h;
                    let mut gw = vec![0.0; 6 * nu];
                    allocation(&model, eta, &mut gw);
                    gw
                };
                let (p, m) = (at(1.0), at(-1.0));
                dgw.extend(p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)));
            }
            let got = of(&d.allocation.entries);
            let scale = dgw.iter().fold(0.0f64, |acc, x| acc.max(x.abs()));
            let err = got.iter().zip(&dgw).fold(0.0f64, |acc, (a, b)| acc.max((a - b).abs())) / scale;
            assert!(err <= 1e-7, "{} dG_w/d eta: {err:e}", model.name);
        }
    }
}
