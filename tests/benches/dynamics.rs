//! Developer benchmarks (divan): generated kernels against the numeric reference on
//! tilthex_arm4, per quantity and all at once, and the inverse dynamics' derivatives.
//! `cargo bench -p skyarm-tests`.
//! The figures in the README come from `skyarm bench`, which measures all of these in one
//! run and prints them as ratios (JSON with `--json`).

use std::hint::black_box;

use skyarm_generated::{FlatKernel, ModelInfo};
use skyarm_spec::reference::Reference;
use skyarm_spec::sample::{Rng, random_state};

fn main() {
    divan::main();
}

/// Random `(q, qd)` pairs.
type States = Vec<(Vec<f64>, Vec<f64>)>;

fn setup() -> (&'static ModelInfo, skyarm_spec::Model, States) {
    let info = skyarm_generated::find("tilthex_arm4").or_else(|| skyarm_generated::MODELS.first()).expect("a compiled model");
    let model = skyarm_sim::compiled_model(info);
    let mut rng = Rng::new(1);
    let states = (0..64).map(|_| random_state(&model, &mut rng, 1.0, 3.0)).collect();
    (info, model, states)
}

fn run_generated(bencher: divan::Bencher, pick: fn(&ModelInfo) -> (FlatKernel<f64>, usize)) {
    let (info, _, states) = setup();
    let (kernel, len) = pick(info);
    let mut out = vec![0.0; len];
    let mut i = 0;
    bencher.bench_local(|| {
        let (q, qd) = &states[i % states.len()];
        i += 1;
        let _ = kernel(black_box(q), black_box(qd), &mut out);
        black_box(&out);
    });
}

#[divan::bench]
fn generated_mass_matrix(b: divan::Bencher) {
    run_generated(b, |m| (m.f64.mass_matrix, m.layout().mass_matrix().len()));
}

#[divan::bench]
fn generated_coriolis(b: divan::Bencher) {
    run_generated(b, |m| (m.f64.coriolis, m.layout().coriolis().len()));
}

#[divan::bench]
fn generated_jacobian_dot(b: divan::Bencher) {
    run_generated(b, |m| (m.f64.jacobian_dot, m.layout().jacobian_dot().len()));
}

#[divan::bench]
fn generated_all(b: divan::Bencher) {
    run_generated(b, |m| (m.f64.evaluate, m.layout().len()));
}

#[divan::bench]
fn numeric_mass_matrix(b: divan::Bencher) {
    let (_, model, states) = setup();
    let mut r = Reference::new(&model);
    let mut out = vec![0.0; model.nq() * model.nq()];
    let mut i = 0;
    b.bench_local(|| {
        r.mass_matrix_into(&mut out, black_box(&states[i % states.len()].0));
        i += 1;
        black_box(&out);
    });
}

#[divan::bench]
fn numeric_coriolis(b: divan::Bencher) {
    let (_, model, states) = setup();
    let mut r = Reference::new(&model);
    let mut out = vec![0.0; model.nq()];
    let mut i = 0;
    b.bench_local(|| {
        let (q, qd) = &states[i % states.len()];
        i += 1;
        r.coriolis_into(&mut out, black_box(q), black_box(qd));
        black_box(&out);
    });
}

#[divan::bench]
fn numeric_jacobian_dot(b: divan::Bencher) {
    let (_, model, states) = setup();
    let mut r = Reference::new(&model);
    let mut out = vec![0.0; 6 * model.nq()];
    let mut i = 0;
    b.bench_local(|| {
        let (q, qd) = &states[i % states.len()];
        i += 1;
        r.jacobian_dot_into(&mut out, black_box(q), black_box(qd));
        black_box(&out);
    });
}

/// A compiled model with derivative kernels (tilthex_arm4 when present), its spec, states
/// and one acceleration; `None` where no model has them.
fn derivative_setup() -> Option<(&'static ModelInfo, skyarm_spec::Model, States, Vec<f64>)> {
    let info = skyarm_generated::find("tilthex_arm4")
        .filter(|m| m.derivatives_f64.is_some())
        .or_else(|| skyarm_generated::MODELS.iter().find(|m| m.derivatives_f64.is_some()))?;
    let model = skyarm_sim::compiled_model(info);
    let mut rng = Rng::new(2);
    let states = (0..64).map(|_| random_state(&model, &mut rng, 1.0, 3.0)).collect();
    let qdd = (0..model.nq()).map(|_| rng.range(-3.0, 3.0)).collect();
    Some((info, model, states, qdd))
}

#[divan::bench]
fn generated_rnea_derivatives(b: divan::Bencher) {
    let Some((info, model, states, qdd)) = derivative_setup() else { return };
    let kernel = info.derivatives_f64.as_ref().map(|k| k.rnea_derivatives).expect("filtered on");
    let mut out = vec![0.0; 2 * model.nq() * model.nq()];
    let mut i = 0;
    b.bench_local(|| {
        let (q, qd) = &states[i % states.len()];
        i += 1;
        let _ = kernel(black_box(q), black_box(qd), black_box(&qdd), &mut out);
        black_box(&out);
    });
}

#[divan::bench]
fn numeric_rnea_derivatives(b: divan::Bencher) {
    let Some((_, model, states, qdd)) = derivative_setup() else { return };
    let r = Reference::new(&model);
    let mut i = 0;
    b.bench_local(|| {
        let (q, qd) = &states[i % states.len()];
        i += 1;
        black_box(r.inverse_dynamics_derivatives(black_box(q), black_box(qd), black_box(&qdd)));
    });
}
