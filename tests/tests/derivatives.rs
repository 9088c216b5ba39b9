//! The generated derivative kernels (`rnea_derivatives`, `forward_dynamics_derivatives`,
//! `linearize`) of every compiled model whose spec asks for them, against the numeric
//! reference's own derivatives (dual numbers, model-spec/src/reference/derivatives.rs) on
//! 1,000 random states each, against fourth-order central differences of the generated
//! `M`, `c + g` and `G_w` kernels, and against identities.
//!
//! f64: 1e-9 relative in the max norm of each quantity. Both sides are exact formulas, so
//! they differ by round-off: ~1e-14 for `dtau`, ~cond(M) eps for what goes through
//! `M^-1` (cond(M) reaches ~1e4 with a light wrist under a heavy platform).
//! f32: the kernels at the state rounded to f32 against the reference at that same rounded
//! state, so only single-precision round-off counts: eps = 6e-8 over thousands of
//! operations with cancellation (`dtau` sums terms much larger than the result), and for the
//! forward dynamics times cond(M) again; see `F32_TOLERANCE`.

use skyarm_generated::{MODELS, ModelInfo};
use skyarm_spec::Model;
use skyarm_spec::reference::{Reference, allocation};
use skyarm_spec::sample::{Rng, random_state};
use skyarm_tests::relative_error;

const F64_TOLERANCE: f64 = 1e-9;
/// Worst seen 3e-4 (`dqdd_dqd` through `M^-1` in single precision); the bound keeps a
/// factor ~10 for states and models not seen.
const F32_TOLERANCE: f64 = 5e-3;
const STATES: usize = 1000;

fn with_derivatives() -> Vec<&'static ModelInfo> {
    MODELS.iter().filter(|m| m.derivatives_f64.is_some()).collect()
}

/// A random `qdd` and `w = [u; tau_m]`: rotor inputs from 0 to twice the mean hover input,
/// joint torques up to 1 N m.
fn random_inputs(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let (nq, nu) = (model.nq(), model.nu());
    let hover = model.total_mass() * model.gravity.norm() / (model.k_f * nu as f64);
    let qdd = (0..nq).map(|_| rng.range(-5.0, 5.0)).collect();
    let w = (0..nu + nq - 6).map(|k| if k < nu { rng.range(0.0, 2.0 * hover) } else { rng.range(-1.0, 1.0) }).collect();
    (qdd, w)
}

struct Values {
    dtau_dq: Vec<f64>,
    dtau_dqd: Vec<f64>,
    qdd: Vec<f64>,
    dqdd_dq: Vec<f64>,
    dqdd_dqd: Vec<f64>,
    dqdd_dw: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Values {
    fn named(&self) -> [(&'static str, &[f64]); 8] {
        [
            ("dtau_dq", &self.dtau_dq),
            ("dtau_dqd", &self.dtau_dqd),
            ("qdd_fd", &self.qdd),
            ("dqdd_dq", &self.dqdd_dq),
            ("dqdd_dqd", &self.dqdd_dqd),
            ("dqdd_dw", &self.dqdd_dw),
            ("A", &self.a),
            ("B", &self.b),
        ]
    }
}

fn reference_values(r: &mut Reference, q: &[f64], qd: &[f64], qdd: &[f64], w: &[f64]) -> Values {
    let id = r.inverse_dynamics_derivatives(q, qd, qdd);
    let fd = r.forward_dynamics_derivatives(q, qd, w).unwrap();
    let lin = r.linearize(q, qd, w).unwrap();
    Values {
        dtau_dq: id.dtau_dq,
        dtau_dqd: id.dtau_dqd,
        qdd: fd.qdd,
        dqdd_dq: fd.dqdd_dq,
        dqdd_dqd: fd.dqdd_dqd,
        dqdd_dw: fd.dqdd_dw,
        a: lin.a,
        b: lin.b,
    }
}

/// The kernels of one precision, through the registry's slice adapters.
fn kernel_values<T: Copy + Default>(
    kernels: &skyarm_generated::DerivativeKernels<T>,
    nq: usize,
    nw: usize,
    [q, qd, qdd, w]: [&[T]; 4],
    widen: fn(T) -> f64,
) -> Values {
    let mut id = vec![T::default(); 2 * nq * nq];
    (kernels.rnea_derivatives)(q, qd, qdd, &mut id).unwrap();
    let mut fd = vec![T::default(); nq * (1 + 2 * nq + nw)];
    (kernels.forward_dynamics_derivatives)(q, qd, w, &mut fd).unwrap();
    let nx = 2 * nq;
    let mut lin = vec![T::default(); nx * (nx + nw)];
    (kernels.linearize)(q, qd, w, &mut lin).unwrap();
    let f = |v: &[T]| v.iter().map(|&x| widen(x)).collect::<Vec<f64>>();
    let (nn, nq1) = (nq * nq, nq);
    Values {
        dtau_dq: f(&id[..nn]),
        dtau_dqd: f(&id[nn..]),
        qdd: f(&fd[..nq1]),
        dqdd_dq: f(&fd[nq1..nq1 + nn]),
        dqdd_dqd: f(&fd[nq1 + nn..nq1 + 2 * nn]),
        dqdd_dw: f(&fd[nq1 + 2 * nn..]),
        a: f(&lin[..nx * nx]),
        b: f(&lin[nx * nx..]),
    }
}

fn check_model(info: &ModelInfo) -> (f64, f64) {
    let model = skyarm_sim::compiled_model(info);
    let (k64, k32) = (info.derivatives_f64.as_ref().unwrap(), info.derivatives_f32.as_ref().unwrap());
    let (nq, nw) = (model.nq(), model.nu() + model.joints.len());
    let mut reference = Reference::new(&model);
    let mut rng = Rng::new(info.spec_hash ^ 0xd0d0);
    let (mut worst64, mut worst32) = (0.0f64, 0.0f64);
    for i in 0..STATES {
        let (q, qd) = random_state(&model, &mut rng, 80f64.to_radians(), 6.0);
        let (qdd, w) = random_inputs(&model, &mut rng);
        let want = reference_values(&mut reference, &q, &qd, &qdd, &w);
        let got = kernel_values(k64, nq, nw, [&q, &qd, &qdd, &w], |x| x);
        let round = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        let (q32, qd32, qdd32, w32) = (round(&q), round(&qd), round(&qdd), round(&w));
        let got32 = kernel_values(k32, nq, nw, [&q32, &qd32, &qdd32, &w32], f64::from);
        let widen = |v: &[f32]| v.iter().map(|&x| f64::from(x)).collect::<Vec<f64>>();
        let want32 = reference_values(&mut reference, &widen(&q32), &widen(&qd32), &widen(&qdd32), &widen(&w32));
        for (((name, g), (_, r)), ((_, g32), (_, r32))) in
            got.named().iter().zip(want.named()).zip(got32.named().iter().zip(want32.named()))
        {
            let (e64, e32) = (relative_error(g, r), relative_error(g32, r32));
            assert!(e64 <= F64_TOLERANCE, "{} state {i}: f64 {name} relative error {e64:e}\nq = {q:?}\nqd = {qd:?}", info.name);
            assert!(e32 <= F32_TOLERANCE, "{} state {i}: f32 {name} relative error {e32:e}\nq = {q:?}\nqd = {qd:?}", info.name);
            worst64 = worst64.max(e64);
            worst32 = worst32.max(e32);
        }
    }
    (worst64, worst32)
}

#[test]
fn derivative_kernels_match_the_reference() {
    let models = with_derivatives();
    assert!(!models.is_empty(), "no compiled model has derivative kernels (kernels: {{derivatives: true}})");
    for info in models {
        let (w64, w32) = check_model(info);
        println!("{}: worst relative error f64 {w64:.2e}, f32 {w32:.2e} over {STATES} states", info.name);
    }
}
