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

use skyarm_generated::{MODELS, ModelInfo, Quantity, SliceKernels};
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

/// The flat layout `evaluate` fills, filled by the one-quantity kernels instead.
fn separate<T: Copy + Default>(k: &SliceKernels<T>, layout: skyarm_generated::Layout, q: &[T], qd: &[T]) -> Vec<T> {
    let mut out = vec![T::default(); layout.len()];
    (k.mass_matrix)(q, qd, &mut out[layout.mass_matrix()]).unwrap();
    (k.coriolis)(q, qd, &mut out[layout.coriolis()]).unwrap();
    (k.gravity)(q, qd, &mut out[layout.gravity()]).unwrap();
    (k.jacobian)(q, qd, &mut out[layout.jacobian()]).unwrap();
    (k.jacobian_dot)(q, qd, &mut out[layout.jacobian_dot()]).unwrap();
    (k.allocation)(q, qd, &mut out[layout.allocation()]).unwrap();
    (k.end_effector)(q, qd, &mut out[layout.position().start..layout.rotation().end]).unwrap();
    out
}

/// `info`'s kernels `k64` and `k32` (the portable or the fused ones), `evaluate` and the
/// one-quantity kernels, against the reference.
fn check_model(info: &ModelInfo, k64: &SliceKernels<f64>, k32: &SliceKernels<f32>) -> (f64, f64) {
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
        (k64.evaluate)(&q, &qd, &mut out64).unwrap();
        let want = reference_values(&mut reference, &q, &qd);
        let (q32, qd32): (Vec<f32>, Vec<f32>) = (q.iter().map(|&x| x as f32).collect(), qd.iter().map(|&x| x as f32).collect());
        (k32.evaluate)(&q32, &qd32, &mut out32).unwrap();
        let rounded = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
        let want32 = reference_values(&mut reference, &rounded(&q32), &rounded(&qd32));
        let got32 = rounded(&out32);
        let (separate64, separate32) = (separate(k64, layout, &q, &qd), rounded(&separate(k32, layout, &q32, &qd32)));
        for ((name, range), (got64, got32)) in ranges.iter().flat_map(|r| [(r, (&out64, &got32)), (r, (&separate64, &separate32))]) {
            let e64 = relative_error(&got64[range.clone()], &want[range.clone()]);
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
        let (w64, w32) = check_model(info, &info.f64, &info.f32);
        println!("{}: worst relative error f64 {w64:.2e}, f32 {w32:.2e} over {STATES} states", info.name);
    }
}

/// The fused kernels (README, "Fused kernels") within the same bounds: a fused multiply-add
/// rounds once where the product and the sum rounded twice, so each operation's error stays
/// within its half ulp and the bounds' reasoning holds unchanged. On a CPU without FMA they
/// are the portable kernels, and this checks that path instead.
#[cfg(feature = "fused")]
#[test]
fn fused_kernels_match_the_numeric_reference() {
    for info in MODELS {
        let (Some(k64), Some(k32)) = (&info.fused_f64, &info.fused_f32) else { panic!("{}: no fused kernels", info.name) };
        let (w64, w32) = check_model(info, k64, k32);
        println!("{} fused (FMA {}): worst relative error f64 {w64:.2e}, f32 {w32:.2e}", info.name, skyarm_model::fused::available());
        // Where the CPU has FMA the fused kernels ran: their entries are not all the portable
        // ones' bits (each rounding saved moves some last bits).
        let model = skyarm_sim::compiled_model(info);
        let (q, qd) = random_state(&model, &mut Rng::new(info.spec_hash), 80f64.to_radians(), 6.0);
        let (mut fused, mut portable) = (vec![0.0; info.layout().len()], vec![0.0; info.layout().len()]);
        (k64.evaluate)(&q, &qd, &mut fused).unwrap();
        (info.f64.evaluate)(&q, &qd, &mut portable).unwrap();
        let differ = fused.iter().zip(&portable).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
        assert_eq!(differ > 0, skyarm_model::fused::available(), "{}: {differ} entries differ from the portable kernels'", info.name);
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
