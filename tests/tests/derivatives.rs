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
use skyarm_spec::reference::Reference;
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

/// Column `k` of `df/dx` by the fourth-order central difference, the step `H` relative to
/// `x_k` where it is larger than 1 (rotor inputs are ~1e5).
fn difference(x: &[f64], k: usize, f: &mut dyn FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    const H: f64 = 1e-3;
    let h = H * x[k].abs().max(1.0);
    let mut at = |s: f64| {
        let mut y = x.to_vec();
        y[k] += s * h;
        f(&y)
    };
    let (p1, m1, p2, m2) = (at(1.0), at(-1.0), at(2.0), at(-2.0));
    (0..p1.len()).map(|i| (8.0 * (p1[i] - m1[i]) - (p2[i] - m2[i])) / (12.0 * h)).collect()
}

/// `df/dx`, row-major, by [`difference`].
fn differences(x: &[f64], f: &mut dyn FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let columns: Vec<Vec<f64>> = (0..x.len()).map(|k| difference(x, k, f)).collect();
    (0..columns[0].len()).flat_map(|r| columns.iter().map(move |c| c[r])).collect()
}

/// The generated f64 kernels `M`, `c + g` and `G_w` of one model, on slices.
struct Generated<'a> {
    info: &'a ModelInfo,
    damping: Vec<f64>,
}

impl Generated<'_> {
    fn mass_matrix(&self, q: &[f64]) -> Vec<f64> {
        let mut m = vec![0.0; self.info.nq * self.info.nq];
        (self.info.f64.mass_matrix)(q, q, &mut m).unwrap();
        m
    }
    /// `tau = M qdd + c + g + D qd`.
    fn torque(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let nq = self.info.nq;
        let (m, mut nle) = (self.mass_matrix(q), vec![0.0; nq]);
        (self.info.f64.nonlinear_effects)(q, qd, &mut nle).unwrap();
        (0..nq).map(|i| nle[i] + self.damping[i] * qd[i] + (0..nq).map(|j| m[i * nq + j] * qdd[j]).sum::<f64>()).collect()
    }
    /// `B(q) w`, row by row.
    fn inputs(&self, q: &[f64], w: &[f64]) -> Vec<f64> {
        let nu = self.info.nu;
        let mut gw = vec![0.0; 6 * nu];
        (self.info.f64.allocation)(q, q, &mut gw).unwrap();
        (0..6).map(|r| (0..nu).map(|i| gw[r * nu + i] * w[i]).sum::<f64>()).chain(w[nu..].iter().copied()).collect()
    }
    /// The forward dynamics kernel's `qdd` and partials, flat.
    fn forward(&self, q: &[f64], qd: &[f64], w: &[f64]) -> Vec<f64> {
        let (nq, nw) = (self.info.nq, w.len());
        let mut out = vec![0.0; nq * (1 + 2 * nq + nw)];
        (self.info.derivatives_f64.as_ref().unwrap().forward_dynamics_derivatives)(q, qd, w, &mut out).unwrap();
        out
    }
    fn inverse(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; 2 * self.info.nq * self.info.nq];
        (self.info.derivatives_f64.as_ref().unwrap().rnea_derivatives)(q, qd, qdd, &mut out).unwrap();
        out
    }
}

/// `||M||_max ||M^-1||_max` (an estimate of the condition number, within a factor `nq^2`),
/// `M^-1` by Gauss-Jordan elimination.
fn condition(m: &[f64], n: usize) -> f64 {
    let mut a = m.to_vec();
    let mut inv: Vec<f64> = (0..n * n).map(|i| f64::from(i % (n + 1) == 0)).collect();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs())).unwrap();
        for k in 0..n {
            a.swap(c * n + k, p * n + k);
            inv.swap(c * n + k, p * n + k);
        }
        let d = a[c * n + c];
        for k in 0..n {
            a[c * n + k] /= d;
            inv[c * n + k] /= d;
        }
        for r in (0..n).filter(|&r| r != c) {
            let f = a[r * n + c];
            for k in 0..n {
                a[r * n + k] -= f * a[c * n + k];
                inv[r * n + k] -= f * inv[c * n + k];
            }
        }
    }
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |acc, x| acc.max(x.abs()));
    norm(m) * norm(&inv)
}

/// The kernels against central differences of the generated `M`, `c + g` (`dtau`) and of
/// their own `qdd` (`dqdd`): truncation `~H^4` and round-off `~eps |f| / H`, which for what
/// goes through `M^-1` is `~cond(M) eps / H` = 2.2e-13 cond(M) at `H = 1e-3`: the bound is
/// 1e-8, or ten times that where `M` is worse conditioned (a 7-DoF arm's `dqdd_dq` differs
/// from its differences by 2.2e-8 while equal to the reference's dual numbers to 1e-12).
#[test]
fn derivative_kernels_match_finite_differences() {
    const FINITE_DIFFERENCE: f64 = 1e-8;
    for info in with_derivatives() {
        let model = skyarm_sim::compiled_model(info);
        let kernels = Generated { info, damping: model.damping() };
        let nq = info.nq;
        let nn = nq * nq;
        let mut rng = Rng::new(info.spec_hash ^ 0xfd);
        for _ in 0..10 {
            let (q, qd) = random_state(&model, &mut rng, 70f64.to_radians(), 3.0);
            let (qdd, w) = random_inputs(&model, &mut rng);
            let (id, fd) = (kernels.inverse(&q, &qd, &qdd), kernels.forward(&q, &qd, &w));
            let qdd_of = |f: Vec<f64>| f[..nq].to_vec();
            let checks = [
                ("dtau_dq", &id[..nn], differences(&q, &mut |x| kernels.torque(x, &qd, &qdd))),
                ("dtau_dqd", &id[nn..], differences(&qd, &mut |x| kernels.torque(&q, x, &qdd))),
                ("dqdd_dq", &fd[nq..nq + nn], differences(&q, &mut |x| qdd_of(kernels.forward(x, &qd, &w)))),
                ("dqdd_dqd", &fd[nq + nn..nq + 2 * nn], differences(&qd, &mut |x| qdd_of(kernels.forward(&q, x, &w)))),
                ("dqdd_dw", &fd[nq + 2 * nn..], differences(&w, &mut |x| qdd_of(kernels.forward(&q, &qd, x)))),
            ];
            let through_inverse = FINITE_DIFFERENCE.max(2.2e-12 * condition(&kernels.mass_matrix(&q), nq));
            for (name, got, want) in checks {
                let err = relative_error(got, &want);
                let bound = if name.starts_with("dqdd") { through_inverse } else { FINITE_DIFFERENCE };
                assert!(err <= bound, "{} {name}: relative error {err:e} (bound {bound:e})", info.name);
            }
            // The forward dynamics' qdd solves tau(q, qd, qdd) = B w.
            let residual = relative_error(&kernels.torque(&q, &qd, &fd[..nq]), &kernels.inputs(&q, &w));
            assert!(residual <= 1e-12, "{}: tau(qdd_fd) = B w to {residual:e}", info.name);
        }
    }
}

/// Identities, with the separate kernels: at rest `dtau_dqd = D` (the Coriolis terms have
/// no slope) and `dtau_dq = dg/dq` (differences of the gravity kernel); `M dqdd_dw = B`.
#[test]
fn derivative_kernels_obey_their_identities() {
    for info in with_derivatives() {
        let model = skyarm_sim::compiled_model(info);
        let kernels = Generated { info, damping: model.damping() };
        let (nq, nw) = (info.nq, info.nu + info.nq - 6);
        let nn = nq * nq;
        let mut rng = Rng::new(info.spec_hash ^ 0x1d);
        for _ in 0..20 {
            let (q, _) = random_state(&model, &mut rng, 70f64.to_radians(), 3.0);
            let zero = vec![0.0; nq];
            let id = kernels.inverse(&q, &zero, &zero);
            for i in 0..nq {
                for k in 0..nq {
                    let want = if i == k { kernels.damping[i] } else { 0.0 };
                    // Exactly: the closed form's velocity partials vanish at qd = 0 (each
                    // term keeps a velocity factor), leaving the constant D.
                    assert_eq!(id[nn + i * nq + k], want, "{}: dtau_dqd[{i}][{k}] at rest", info.name);
                }
            }
            let gravity = |x: &[f64]| {
                let mut g = vec![0.0; nq];
                (info.f64.gravity)(x, x, &mut g).unwrap();
                g
            };
            let dg_dq = differences(&q, &mut |x| gravity(x));
            let scale = model.total_mass() * model.gravity.norm();
            let err = id[..nn].iter().zip(&dg_dq).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale;
            assert!(err <= 1e-9, "{}: dtau_dq = dg/dq at rest: {err:e}", info.name);
            let (_, w) = random_inputs(&model, &mut rng);
            let fd = kernels.forward(&q, &zero, &w);
            let m = kernels.mass_matrix(&q);
            for c in 0..nw {
                let e: Vec<f64> = (0..nw).map(|k| f64::from(k == c)).collect();
                let b = kernels.inputs(&q, &e);
                let mb: Vec<f64> = (0..nq).map(|i| (0..nq).map(|j| m[i * nq + j] * fd[nq + 2 * nn + j * nw + c]).sum()).collect();
                let err = relative_error(&mb, &b);
                assert!(err <= 1e-12, "{}: M dqdd_dw = B, column {c}: {err:e}", info.name);
            }
        }
    }
}
