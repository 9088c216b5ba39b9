//! `skyarm bench`'s batched figures: each batched kernel against the single-state kernel of
//! the same precision on the same random states, in one run, interleaved (README, "Batched
//! kernels"). Times are nanoseconds per state; a speedup is the median over rounds of each
//! round's single / batched ratio. Every width runs at every instruction set this CPU has,
//! and the JSON's `batched_f64` / `batched_f32` are the width and set that minimise `all`.

use std::hint::black_box;

use serde::Serialize;
use skyarm_model::registry::{BatchKernel, BatchKernels, FlatKernel, ModelInfo, SliceKernels};
use skyarm_model::{Isa, Simd};
use skyarm_sim::timing::{interleaved, median};

use super::timed::{Timed, kernel};

/// The quantities with batched kernels.
const QUANTITIES: [Timed; 4] = [Timed::All, Timed::MassMatrix, Timed::NonlinearEffects, Timed::Jacobian];

/// Per-state figures of one width at one instruction set.
#[derive(Clone, Debug, Serialize)]
#[allow(non_snake_case)]
pub struct Batched {
    pub precision: &'static str,
    pub lanes: usize,
    pub isa: &'static str,
    /// ns per state.
    pub all: f64,
    pub M: f64,
    pub nle: f64,
    pub J: f64,
    /// The single-state kernel's ns per state, same rounds.
    pub single: PerQuantity,
    /// single / batched, the median of the per-round ratios.
    pub speedup: PerQuantity,
}

#[derive(Clone, Debug, Default, Serialize)]
#[allow(non_snake_case)]
pub struct PerQuantity {
    pub all: f64,
    pub M: f64,
    pub nle: f64,
    pub J: f64,
}

impl PerQuantity {
    fn set(&mut self, quantity: Timed, value: f64) {
        match quantity {
            Timed::All => self.all = value,
            Timed::MassMatrix => self.M = value,
            Timed::NonlinearEffects => self.nle = value,
            Timed::Jacobian => self.J = value,
            other => unreachable!("a batched quantity: {other:?}"),
        }
    }
}

/// Both precisions' best, and every width at every instruction set.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub batched_f64: Option<Batched>,
    pub batched_f32: Option<Batched>,
    /// The widest instruction set this CPU has.
    pub batched_isa: &'static str,
    pub batched_all: Vec<Batched>,
}

/// A batched and a single-state kernel of one quantity, with its output length per state.
fn pair<T>(b: &BatchKernels<T>, s: &SliceKernels<T>, info: &ModelInfo, quantity: Timed) -> (BatchKernel<T>, FlatKernel<T>, usize) {
    let batched = match quantity {
        Timed::All => b.evaluate,
        Timed::MassMatrix => b.mass_matrix,
        Timed::NonlinearEffects => b.nonlinear_effects,
        Timed::Jacobian => b.jacobian,
        other => unreachable!("a batched quantity: {other:?}"),
    };
    let (single, len) = kernel(s, info, quantity);
    (batched, single, len)
}

/// States `[b L, (b + 1) L)` of `states` (one state per row) as structure of arrays.
pub fn pack<T: Copy + Default>(states: &[Vec<T>], lanes: usize) -> Vec<Vec<T>> {
    states
        .chunks_exact(lanes)
        .map(|batch| {
            let n = batch[0].len();
            let mut soa = vec![T::default(); n * lanes];
            for (l, state) in batch.iter().enumerate() {
                for (i, &x) in state.iter().enumerate() {
                    soa[i * lanes + l] = x;
                }
            }
            soa
        })
        .collect()
}

/// One width at one instruction set against the single-state kernels.
fn measure<T: Copy + Default>(
    precision: &'static str,
    info: &ModelInfo,
    batch: &BatchKernels<T>,
    single: &SliceKernels<T>,
    simd: Simd,
    (q, qd): (&[Vec<T>], &[Vec<T>]),
    rounds: usize,
) -> Batched {
    let lanes = batch.lanes;
    let (bq, bqd) = (pack(q, lanes), pack(qd, lanes));
    let batches = bq.len();
    let (mut times, mut singles, mut speedup) = (PerQuantity::default(), PerQuantity::default(), PerQuantity::default());
    for quantity in QUANTITIES {
        let (kb, ks, len) = pair(batch, single, info, quantity);
        let mut out_b = vec![T::default(); len * lanes];
        let mut out_s = vec![T::default(); len];
        let mut batched = |b: usize| {
            let r = kb(simd, black_box(&bq[b]), black_box(&bqd[b]), &mut out_b);
            black_box((&r, &out_b));
        };
        let mut one_by_one = |b: usize| {
            for s in b * lanes..(b + 1) * lanes {
                let r = ks(black_box(&q[s]), black_box(&qd[s]), &mut out_s);
                black_box((&r, &out_s));
            }
        };
        let t = interleaved(rounds, batches, &mut [&mut batched, &mut one_by_one]);
        let per_state = |v: &[f64]| median(v) / lanes as f64;
        times.set(quantity, per_state(&t[0]));
        singles.set(quantity, per_state(&t[1]));
        let ratios: Vec<f64> = t[1].iter().zip(&t[0]).map(|(s, b)| s / b).collect();
        speedup.set(quantity, median(&ratios));
    }
    Batched { precision, lanes, isa: simd.isa().name(), all: times.all, M: times.M, nle: times.nle, J: times.J, single: singles, speedup }
}

/// Every width of `info` at every instruction set up to this CPU's, on the states `q`, `qd`
/// (f64; f32 by rounding), `None` where the binary has no batched kernels.
pub fn bench(info: &ModelInfo, q: &[Vec<f64>], qd: &[Vec<f64>], rounds: usize) -> Option<Report> {
    if info.batched_f64.is_empty() {
        return None;
    }
    let detected = Simd::detect();
    let narrow = |v: &[Vec<f64>]| v.iter().map(|x| x.iter().map(|&y| y as f32).collect()).collect::<Vec<Vec<f32>>>();
    let (q32, qd32) = (narrow(q), narrow(qd));
    let mut all = Vec::new();
    let (mut best64, mut best32): (Option<Batched>, Option<Batched>) = (None, None);
    for isa in Isa::ALL.into_iter().filter(|&i| i <= detected.isa()) {
        let simd = detected.at_most(isa);
        for b in info.batched_f64 {
            let m = measure("f64", info, b, &info.f64, simd, (q, qd), rounds);
            if best64.as_ref().is_none_or(|x| m.all < x.all) {
                best64 = Some(m.clone());
            }
            all.push(m);
        }
        for b in info.batched_f32 {
            let m = measure("f32", info, b, &info.f32, simd, (&q32, &qd32), rounds);
            if best32.as_ref().is_none_or(|x| m.all < x.all) {
                best32 = Some(m.clone());
            }
            all.push(m);
        }
    }
    Some(Report { batched_f64: best64, batched_f32: best32, batched_isa: detected.isa().name(), batched_all: all })
}
