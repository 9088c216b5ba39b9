//! Every compiled model (the shipped ones, or those of `$SKYARM_MODELS`) against the numeric
//! reference built from the same spec, on 1,000 random states each: pitch and roll up to
//! +-80 deg, joints inside and exactly at their limits, velocities up to 6 rad/s or m/s.
//!
//! f64: 1e-10 relative in the max norm of each quantity. The kernels and the reference are
//! different exact formulas (Lagrangian and d'Alembert against RNEA and CRBA), so they differ
//! by round-off alone; the worst case, c at high pitch where terms cancel, is ~1e-13.
//! f32: 1e-4 relative. Inputs are rounded to f32 first and the reference is evaluated at the
//! rounded state, so only the kernels' own single-precision round-off counts: a few
//! hundred operations at eps = 6e-8, amplified by the same cancellation.

use skyarm_generated::{MODELS, ModelInfo, Quantity};
use skyarm_spec::reference::{Reference, allocation};
use skyarm_spec::sample::{Rng, random_state};
use skyarm_tests::relative_error;

const F64_TOLERANCE: f64 = 1e-10;
const F32_TOLERANCE: f64 = 1e-4;
const STATES: usize = 1000;

fn reference_values(reference: &mut Reference, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let model = reference.model().clone();
    let mut gw = vec![0.0; 6 * model.nu()];
    allocation(&model, [q[3], q[4], q[5]], &mut gw);
    let pose = reference.end_effector(q);
    let mut out = reference.mass_matrix(q);
    out.extend(reference.coriolis(q, qd));
    out.extend(reference.gravity(q));
    out.extend(reference.jacobian(q));
    out.extend(reference.jacobian_dot(q, qd));
    out.extend(gw);
    out.extend(pose.pos.0);
    out.extend(pose.rot.0.concat());
    out
}

fn check_model(info: &ModelInfo) -> (f64, f64) {
    let model = skyarm_sim::compiled_model(info);
    assert_eq!(model.hash, info.spec_hash, "{}: compiled from another version of the spec", info.name);
    let mut reference = Reference::new(&model);
    let layout = info.layout();
    let ranges: Vec<(&str, std::ops::Range<usize>)> = Quantity::ALL.iter().map(|q| (q.symbol(), layout.range(*q))).collect();
    let mut rng = Rng::new(info.spec_hash ^ 0x5eed);
    let (mut worst64, mut worst32) = (0.0f64, 0.0f64);
    let mut out64 = vec![0.0; layout.len()];
    let mut out32 = vec![0.0f32; layout.len()];
    for i in 0..STATES {
        let (q, qd) = random_state(&model, &mut rng, 80f64.to_radians(), 6.0);
        (info.f64.evaluate)(&q, &qd, &mut out64).unwrap();
        let want = reference_values(&mut reference, &q, &qd);
        let (q32, qd32): (Vec<f32>, Vec<f32>) = (q.iter().map(|&x| x as f32).collect(), qd.iter().map(|&x| x as f32).collect());
        (info.f32.evaluate)(&q32, &qd32, &mut out32).unwrap();
        let rounded = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
        let want32 = reference_values(&mut reference, &rounded(&q32), &rounded(&qd32));
        let got32 = rounded(&out32);
        for (name, range) in &ranges {
            let e64 = relative_error(&out64[range.clone()], &want[range.clone()]);
            let e32 = relative_error(&got32[range.clone()], &want32[range.clone()]);
            assert!(e64 <= F64_TOLERANCE, "{} state {i}: f64 {name} relative error {e64:e}\nq = {q:?}\nqd = {qd:?}", info.name);
            assert!(e32 <= F32_TOLERANCE, "{} state {i}: f32 {name} relative error {e32:e}\nq = {q:?}\nqd = {qd:?}", info.name);
            if std::env::var("SKYARM_DEBUG").is_ok() && e64 > 1e-12 {
                println!("{} {name} {e64:e} q={q:?} qd={qd:?}", info.name);
            }
            worst64 = worst64.max(e64);
            worst32 = worst32.max(e32);
        }
    }
    (worst64, worst32)
}

#[test]
fn generated_kernels_match_the_numeric_reference() {
    assert!(!MODELS.is_empty(), "no compiled models");
    for info in MODELS {
        let (w64, w32) = check_model(info);
        println!("{}: worst relative error f64 {w64:.2e}, f32 {w32:.2e} over {STATES} states", info.name);
    }
}

#[test]
fn one_quantity_kernels_equal_the_all_in_one_kernel() {
    for info in MODELS {
        let model = skyarm_sim::compiled_model(info);
        let mut rng = Rng::new(info.spec_hash);
        let mut all = vec![0.0; info.layout().len()];
        let mut separate = all.clone();
        for _ in 0..100 {
            let (q, qd) = random_state(&model, &mut rng, 80f64.to_radians(), 6.0);
            (info.f64.evaluate)(&q, &qd, &mut all).unwrap();
            let layout = info.layout();
            let k = &info.f64;
            (k.mass_matrix)(&q, &qd, &mut separate[layout.mass_matrix()]).unwrap();
            (k.coriolis)(&q, &qd, &mut separate[layout.coriolis()]).unwrap();
            (k.gravity)(&q, &qd, &mut separate[layout.gravity()]).unwrap();
            // c + g has a kernel of its own, by another formula than the sum of evaluate's c
            // and g (one recursion with gravity as a base acceleration, when that is
            // shorter): equal to round-off (a few ulps of the largest entry), not bit for bit.
            let mut fused = vec![0.0; info.nq];
            (k.nonlinear_effects)(&q, &qd, &mut fused).unwrap();
            let sum: Vec<f64> = all[layout.coriolis()].iter().zip(&all[layout.gravity()]).map(|(c, g)| c + g).collect();
            let e = relative_error(&fused, &sum);
            assert!(e <= 1e-13, "{}: c + g in one pass differs from evaluate's c and g by {e:e}", info.name);
            (k.jacobian)(&q, &qd, &mut separate[layout.jacobian()]).unwrap();
            (k.jacobian_dot)(&q, &qd, &mut separate[layout.jacobian_dot()]).unwrap();
            (k.allocation)(&q, &qd, &mut separate[layout.allocation()]).unwrap();
            (k.end_effector)(&q, &qd, &mut separate[layout.position().start..layout.rotation().end]).unwrap();
            let differ = all.iter().zip(&separate).position(|(a, b)| a.to_bits() != b.to_bits());
            assert!(differ.is_none(), "{}: entry {differ:?} differs between evaluate and the one-quantity kernels", info.name);
        }
    }
}

#[test]
fn flat_adapters_refuse_wrong_lengths() {
    for info in MODELS {
        let mut out = vec![0.0; info.layout().len()];
        let q = vec![0.0; info.nq];
        assert!((info.f64.evaluate)(&q[1..], &q, &mut out).is_err());
        assert!((info.f64.evaluate)(&q, &q, &mut out[1..]).is_err());
        assert!((info.f64.evaluate)(&q, &q, &mut out).is_ok());
    }
}
