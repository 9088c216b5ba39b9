//! Timing for benchmarks on a shared machine: interleaved rounds and medians, so that the
//! figures compare as ratios measured in one run.

use std::time::Instant;

/// Median over `rounds` of the mean ns per state of `f` over `n` states.
pub fn time(rounds: usize, n: usize, mut f: impl FnMut(usize)) -> f64 {
    let samples = interleaved(rounds, n, &mut [&mut f]);
    median(&samples[0])
}

/// Per round, the mean ns per state of each of `fs` over `n` states, after a warm-up round.
/// The functions take turns within every round, so that a slow spell of a shared machine
/// falls on all of them alike and their ratio in that round stays true.
pub fn interleaved(rounds: usize, n: usize, fs: &mut [&mut dyn FnMut(usize)]) -> Vec<Vec<f64>> {
    for f in fs.iter_mut() {
        (0..n).for_each(&mut *f);
    }
    let mut samples = vec![Vec::with_capacity(rounds); fs.len()];
    for _ in 0..rounds {
        for (f, out) in fs.iter_mut().zip(samples.iter_mut()) {
            let start = Instant::now();
            (0..n).for_each(&mut *f);
            out.push(start.elapsed().as_nanos() as f64 / n as f64);
        }
    }
    samples
}

pub fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
