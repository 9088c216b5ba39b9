//! The batched kernels equal the single-state kernels bit for bit, lane by lane, for every
//! compiled model (CI adds random specs nobody tuned, split into small parts), every width,
//! and every instruction set this CPU runs: the same IEEE operations in the same order per
//! lane, no fused multiply-add. Among the random states, one lane per batch has a joint
//! angle outside the sine-cosine's branch-free range, which sends that state's angles (and
//! only that state's) to `libm`, as its single call does. A NaN compares equal to a NaN
//! (LLVM may commute an operation, which changes only which NaN payload propagates).
//!
//! Built with the `batched` feature: `cargo test --release -p skyarm-tests --features batched
//! --test batched` (`.ci/run`, step "batched kernels").

#![cfg(feature = "batched")]

use skyarm_generated::{MODELS, ModelInfo};
use skyarm_model::registry::{BatchKernel, BatchKernels, FlatKernel, SliceKernels};
use skyarm_model::{Isa, Simd};
use skyarm_spec::sample::{Rng, random_state};

trait Bits: Copy + Default + std::fmt::Debug {
    fn same(self, other: Self) -> bool;
    fn from_f64(x: f64) -> Self;
}

impl Bits for f64 {
    fn same(self, other: f64) -> bool {
        self.to_bits() == other.to_bits() || (self.is_nan() && other.is_nan())
    }
    fn from_f64(x: f64) -> f64 {
        x
    }
}

impl Bits for f32 {
    fn same(self, other: f32) -> bool {
        self.to_bits() == other.to_bits() || (self.is_nan() && other.is_nan())
    }
    fn from_f64(x: f64) -> f32 {
        x as f32
    }
}

fn kernels<T>(b: &BatchKernels<T>, s: &SliceKernels<T>, info: &ModelInfo) -> [(&'static str, BatchKernel<T>, FlatKernel<T>, usize); 4] {
    let layout = info.layout();
    [
        ("evaluate", b.evaluate, s.evaluate, layout.len()),
        ("mass_matrix", b.mass_matrix, s.mass_matrix, layout.mass_matrix().len()),
        ("nonlinear_effects", b.nonlinear_effects, s.nonlinear_effects, layout.coriolis().len()),
        ("jacobian", b.jacobian, s.jacobian, layout.jacobian().len()),
    ]
}

fn check<T: Bits>(info: &ModelInfo, batch: &BatchKernels<T>, single: &SliceKernels<T>, simd: Simd, precision: &str) {
    let model = skyarm_sim::compiled_model(info);
    let (n, lanes) = (info.nq, batch.lanes);
    let mut rng = Rng::new(info.spec_hash ^ lanes as u64);
    for round in 0..3 {
        let mut states: Vec<(Vec<f64>, Vec<f64>)> = (0..lanes).map(|_| random_state(&model, &mut rng, 80f64.to_radians(), 3.0)).collect();
        if n > 6 {
            // One state per batch past the branch-free range (|angle| >= 1e6).
            states[round % lanes].0[6] = 3.0e6 + round as f64;
        }
        let soa = |velocities: bool| -> Vec<T> {
            let mut v = vec![T::default(); n * lanes];
            for (l, (q, qd)) in states.iter().enumerate() {
                let x = if velocities { qd } else { q };
                for i in 0..n {
                    v[i * lanes + l] = T::from_f64(x[i]);
                }
            }
            v
        };
        let (q, qd) = (soa(false), soa(true));
        for (name, kb, ks, len) in kernels(batch, single, info) {
            let mut out = vec![T::default(); len * lanes];
            kb(simd, &q, &qd, &mut out).unwrap();
            for (l, (sq, sqd)) in states.iter().enumerate() {
                let (sq, sqd): (Vec<T>, Vec<T>) =
                    (sq.iter().map(|&x| T::from_f64(x)).collect(), sqd.iter().map(|&x| T::from_f64(x)).collect());
                let mut want = vec![T::default(); len];
                ks(&sq, &sqd, &mut want).unwrap();
                for (e, w) in want.iter().enumerate() {
                    let got = out[e * lanes + l];
                    assert!(
                        got.same(*w),
                        "{} {precision}x{lanes} {:?} {name}: entry {e} of state {l}: {got:?} against the single call's {w:?}",
                        info.name,
                        simd.isa()
                    );
                }
            }
            // Wrong lengths are refused, never read past.
            assert!(kb(simd, &q[1..], &qd, &mut out).is_err());
            assert!(kb(simd, &q, &qd, &mut out[1..]).is_err());
        }
    }
}

#[test]
fn batched_kernels_equal_single_calls_bit_for_bit() {
    let detected = Simd::detect();
    for info in MODELS {
        assert_eq!(info.batched_f64.iter().map(|b| b.lanes).collect::<Vec<_>>(), [4, 8], "{}", info.name);
        assert_eq!(info.batched_f32.iter().map(|b| b.lanes).collect::<Vec<_>>(), [8, 16], "{}", info.name);
        for isa in Isa::ALL.into_iter().filter(|&i| i <= detected.isa()) {
            let simd = detected.at_most(isa);
            for b in info.batched_f64 {
                check(info, b, &info.f64, simd, "f64");
            }
            for b in info.batched_f32 {
                check(info, b, &info.f32, simd, "f32");
            }
        }
    }
}
