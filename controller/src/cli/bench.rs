//! `skyarm bench`: generated kernels (f64, f32) against the numeric reference on the same
//! random states, in one process and one run, so that the figures compare as ratios.
//! Each figure is the median over rounds of the mean time per call over all states, after a
//! warm-up round; results pass through `black_box` so that nothing is optimised away.

use std::hint::black_box;
use std::time::Instant;

use serde::Serialize;
use skyarm_generated::{Kernels, ModelInfo};
use skyarm_spec::Model;
use skyarm_spec::reference::{Reference, allocation};
use skyarm_spec::sample::{Rng, random_state};

use crate::control::{Controller, Desired};
use crate::sim::PlantStep;

/// Nanoseconds per call of each quantity.
#[derive(Clone, Debug, Default, Serialize)]
#[allow(non_snake_case)]
pub struct Times {
    pub M: f64,
    pub c: f64,
    pub g: f64,
    pub J: f64,
    pub Jdot: f64,
    pub Gw: f64,
    pub all: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub model: String,
    pub nq: usize,
    pub nu: usize,
    pub states: usize,
    pub rounds: usize,
    pub generated_f64: Times,
    pub generated_f32: Times,
    pub numeric: Times,
    /// numeric / generated f64, per quantity.
    pub speedup_f64: Times,
    pub controller_step: f64,
    pub sim_step: f64,
    pub codegen_ms: f64,
    /// Operation counts by quantity, before and after optimisation (as `skyarm stats`).
    pub ops: serde_json::Map<String, serde_json::Value>,
}

/// Median over `rounds` of the mean ns per state of `f` over `n` states.
fn time(rounds: usize, n: usize, mut f: impl FnMut(usize)) -> f64 {
    for i in 0..n {
        f(i);
    }
    let mut samples: Vec<f64> = (0..rounds)
        .map(|_| {
            let start = Instant::now();
            for i in 0..n {
                f(i);
            }
            start.elapsed().as_nanos() as f64 / n as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[rounds / 2]
}

fn generated<T: Copy + Default>(k: &Kernels<T>, info: &ModelInfo, q: &[Vec<T>], qd: &[Vec<T>], rounds: usize) -> Times {
    let n = q.len();
    let layout = info.layout();
    let mut out = vec![T::default(); layout.len()];
    let mut one = |kernel: skyarm_generated::FlatKernel<T>, len: usize| {
        time(rounds, n, |i| {
            let r = kernel(black_box(&q[i]), black_box(&qd[i]), &mut out[..len]);
            black_box((&r, &out));
        })
    };
    Times {
        M: one(k.mass_matrix, layout.mass_matrix().len()),
        c: one(k.coriolis, layout.coriolis().len()),
        g: one(k.gravity, layout.gravity().len()),
        J: one(k.jacobian, layout.jacobian().len()),
        Jdot: one(k.jacobian_dot, layout.jacobian_dot().len()),
        Gw: one(k.allocation, layout.allocation().len()),
        all: one(k.evaluate, layout.len()),
    }
}

fn numeric(model: &Model, q: &[Vec<f64>], qd: &[Vec<f64>], rounds: usize) -> Times {
    let n = q.len();
    let (nq, nu) = (model.nq(), model.nu());
    let mut r = Reference::new(model);
    let mut m = vec![0.0; nq * nq];
    let mut v = vec![0.0; nq];
    let mut j = vec![0.0; 6 * nq];
    let mut gw = vec![0.0; 6 * nu];
    Times {
        M: time(rounds, n, |i| {
            r.mass_matrix_into(&mut m, black_box(&q[i]));
            black_box(&m);
        }),
        c: time(rounds, n, |i| {
            r.coriolis_into(&mut v, black_box(&q[i]), black_box(&qd[i]));
            black_box(&v);
        }),
        g: time(rounds, n, |i| {
            r.gravity_into(&mut v, black_box(&q[i]));
            black_box(&v);
        }),
        J: time(rounds, n, |i| {
            r.jacobian_into(&mut j, black_box(&q[i]));
            black_box(&j);
        }),
        Jdot: time(rounds, n, |i| {
            r.jacobian_dot_into(&mut j, black_box(&q[i]), black_box(&qd[i]));
            black_box(&j);
        }),
        Gw: time(rounds, n, |i| {
            allocation(model, [q[i][3], q[i][4], q[i][5]], &mut gw);
            black_box(&gw);
        }),
        // Everything the kernels' `evaluate` returns, each by the reference's own algorithm.
        all: time(rounds, n, |i| {
            let (q, qd) = (black_box(&q[i]), black_box(&qd[i]));
            r.mass_matrix_into(&mut m, q);
            black_box(&m);
            r.coriolis_into(&mut v, q, qd);
            black_box(&v);
            r.gravity_into(&mut v, q);
            black_box(&v);
            r.jacobian_into(&mut j, q);
            black_box(&j);
            r.jacobian_dot_into(&mut j, q, qd);
            black_box(&j);
            allocation(model, [q[3], q[4], q[5]], &mut gw);
            black_box(&gw);
            black_box(r.end_effector(q));
        }),
    }
}

/// The whole benchmark on `states` random states of `info`.
pub fn bench(info: &'static ModelInfo, states: usize, rounds: usize) -> Result<Report, String> {
    let model = skyarm_spec::load(info.spec_file).map_err(|e| e.to_string())?;
    let mut rng = Rng::new(1000);
    let (q, qd): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (0..states).map(|_| random_state(&model, &mut rng, 80f64.to_radians(), 3.0)).unzip();
    let narrow = |v: &[Vec<f64>]| v.iter().map(|x| x.iter().map(|&y| y as f32).collect()).collect::<Vec<Vec<f32>>>();
    let (q32, qd32) = (narrow(&q), narrow(&qd));
    let g64 = generated(&info.f64, info, &q, &qd, rounds);
    let g32 = generated(&info.f32, info, &q32, &qd32, rounds);
    let num = numeric(&model, &q, &qd, rounds);
    let ratio = |a: f64, b: f64| a / b;
    let speedup = Times {
        M: ratio(num.M, g64.M),
        c: ratio(num.c, g64.c),
        g: ratio(num.g, g64.g),
        J: ratio(num.J, g64.J),
        Jdot: ratio(num.Jdot, g64.Jdot),
        Gw: ratio(num.Gw, g64.Gw),
        all: ratio(num.all, g64.all),
    };
    // One controller step: kernels, faer SVD pseudo-inverse, redundancy, allocation.
    let mut controller = Controller::new(info, &model);
    let hover: Vec<Vec<f64>> =
        q.iter().map(|x| x.iter().enumerate().map(|(k, v)| if k == 3 || k == 4 { v * 0.1 } else { *v }).collect()).collect();
    let desired: Vec<Desired> = hover
        .iter()
        .map(|x| {
            let (p, r) = controller.end_effector(x);
            Desired::at_rest(p, r)
        })
        .collect();
    let controller_step = time(rounds, states, |i| {
        let _ = black_box(controller.step(black_box(&hover[i]), black_box(&qd[i]), &desired[i]));
    });
    let mut plant = PlantStep::new(&model, &hover[0], 380.0);
    let sim_step = time(rounds, states, |_| {
        black_box(plant.step(1e-3));
    });
    let (stats, _) = super::codegen::stats(&model);
    Ok(Report {
        model: info.name.to_string(),
        nq: info.nq,
        nu: info.nu,
        states,
        rounds,
        generated_f64: g64,
        generated_f32: g32,
        numeric: num,
        speedup_f64: speedup,
        controller_step,
        sim_step,
        codegen_ms: stats.generation_ms,
        ops: stats.quantities.iter().map(|q| (q.quantity.clone(), serde_json::json!({"before": q.before, "after": q.after}))).collect(),
    })
}

pub fn render(r: &Report) -> String {
    let mut out =
        format!("{} (nq = {}, nu = {}): ns per call, median of {} rounds over {} states\n", r.model, r.nq, r.nu, r.rounds, r.states);
    out += &format!("{:<6} {:>12} {:>12} {:>12} {:>9}\n", "", "generated64", "generated32", "numeric", "speedup");
    let rows = [
        ("M", r.generated_f64.M, r.generated_f32.M, r.numeric.M),
        ("c", r.generated_f64.c, r.generated_f32.c, r.numeric.c),
        ("g", r.generated_f64.g, r.generated_f32.g, r.numeric.g),
        ("J", r.generated_f64.J, r.generated_f32.J, r.numeric.J),
        ("Jdot", r.generated_f64.Jdot, r.generated_f32.Jdot, r.numeric.Jdot),
        ("Gw", r.generated_f64.Gw, r.generated_f32.Gw, r.numeric.Gw),
        ("all", r.generated_f64.all, r.generated_f32.all, r.numeric.all),
    ];
    for (name, a, b, c) in rows {
        out += &format!("{name:<6} {a:>12.1} {b:>12.1} {c:>12.1} {:>8.1}x\n", c / a);
    }
    out += &format!(
        "controller step {:.0} ns, simulation step (RK4) {:.0} ns, code generation {:.1} ms\n",
        r.controller_step, r.sim_step, r.codegen_ms
    );
    out
}
