//! `skyarm bench`'s fused kernels (README, "Fused kernels"): each quantity's fused kernel
//! against the portable one on the same states, interleaved in one run, f64 and f32; the
//! speedup the median of the per-round ratios (portable / fused). `None` in a binary built
//! without `--features fused`, or on a CPU without FMA (where the fused kernels are the
//! portable ones).

use std::hint::black_box;

use serde::Serialize;
use skyarm_model::registry::{ModelInfo, SliceKernels};
use skyarm_sim::timing::{interleaved, median};

use super::timed::{QUANTITIES, Times, kernel};

/// Nanoseconds per call of the fused kernels, and portable / fused per quantity.
#[derive(Clone, Debug, Serialize)]
pub struct Fused {
    pub fused_f64: Times,
    pub fused_f32: Times,
    pub speedup_f64: Times,
    pub speedup_f32: Times,
}

/// One precision: the fused kernels' times and their speedups over the portable ones.
fn compare<T: Copy + Default>(
    info: &ModelInfo,
    portable: &SliceKernels<T>,
    fused: &SliceKernels<T>,
    states: &[(Vec<T>, Vec<T>)],
    rounds: usize,
) -> (Times, Times) {
    let (mut times, mut speedups) = (Times::default(), Times::default());
    let mut out = vec![T::default(); info.layout().len()];
    for quantity in QUANTITIES {
        let ((p, len), (f, _)) = (kernel(portable, info, quantity), kernel(fused, info, quantity));
        let mut out_p = out.clone();
        let mut portable_kernel = |i: usize| {
            let r = p(black_box(&states[i].0), black_box(&states[i].1), &mut out_p[..len]);
            black_box((&r, &out_p));
        };
        let mut fused_kernel = |i: usize| {
            let r = f(black_box(&states[i].0), black_box(&states[i].1), &mut out[..len]);
            black_box((&r, &out));
        };
        let t = interleaved(rounds, states.len(), &mut [&mut portable_kernel, &mut fused_kernel]);
        times.set(quantity, median(&t[1]));
        let ratios: Vec<f64> = t[0].iter().zip(&t[1]).map(|(p, f)| p / f).collect();
        speedups.set(quantity, median(&ratios));
    }
    (times, speedups)
}

pub fn bench(info: &ModelInfo, q: &[Vec<f64>], qd: &[Vec<f64>], rounds: usize) -> Option<Fused> {
    let (f64s, f32s) = (info.fused_f64.as_ref()?, info.fused_f32.as_ref()?);
    if !skyarm_model::fused::available() {
        return None;
    }
    let states64: Vec<(Vec<f64>, Vec<f64>)> = q.iter().cloned().zip(qd.iter().cloned()).collect();
    let narrow = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
    let states32: Vec<(Vec<f32>, Vec<f32>)> = states64.iter().map(|(q, qd)| (narrow(q), narrow(qd))).collect();
    let (fused_f64, speedup_f64) = compare(info, &info.f64, f64s, &states64, rounds);
    let (fused_f32, speedup_f32) = compare(info, &info.f32, f32s, &states32, rounds);
    Some(Fused { fused_f64, fused_f32, speedup_f64, speedup_f32 })
}
