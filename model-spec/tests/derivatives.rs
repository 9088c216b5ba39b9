//! The reference's derivatives (`reference/derivatives.rs`, dual numbers) against
//! Pinocchio 4.1's (`tests/golden/derivative_*.json`: computeRNEADerivatives, and the forward
//! dynamics' partials with the attitude dependence of G_w by complex step), against
//! fourth-order central differences of the reference's own f64 dynamics, and against
//! identities: `dtau_dqd = D` at `qd = 0`, `dtau_dq = dg/dq` at `qd = qdd = 0`,
//! `M dqdd_dw = B` with the separate `M` and `G_w`.

use skyarm_spec::Model;
use skyarm_spec::reference::{Reference, allocation};
use skyarm_spec::sample::{Rng, random_state, test_models};

/// Against Pinocchio: both sides exact to round-off (worst seen 3.2e-13, in `dqdd_dqd`,
/// which goes through `M^-1`); the bound leaves two orders for other platforms' libm.
const ROUND_OFF: f64 = 1e-11;
/// Against central differences with `H`: truncation `~H^4 f^(5)` and round-off
/// `~eps |f| / H`; the forward dynamics' round-off is that of the solve with `M`
/// (`~cond(M) eps`) over `H` (worst seen 1.0e-9, `dqdd_dqd` of tilthex_arm4; the inverse
/// dynamics' ~1e-11).
const FINITE_DIFFERENCE: f64 = 1e-8;
const H: f64 = 1e-3;

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    match v {
        serde_json::Value::Array(items) => items.iter().flat_map(numbers).collect(),
        x => vec![x.as_f64().unwrap()],
    }
}

fn relative(got: &[f64], want: &[f64]) -> f64 {
    relative_to(got, want, 1e-300)
}

/// The max-norm error over the larger of `want`'s max norm and `floor` (the natural size of a
/// quantity that may be zero, such as `dg/dq` of a bare platform).
fn relative_to(got: &[f64], want: &[f64], floor: f64) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(floor, |m, x| m.max(x.abs()));
    got.iter().zip(want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale
}

#[test]
fn derivatives_match_pinocchio() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden");
    let model = skyarm_spec::load(format!("{dir}/golden_arm2.yaml")).unwrap();
    let read = |f: &str| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(format!("{dir}/{f}")).unwrap()).unwrap() };
    let (states, expected) = (read("derivative_states.json"), read("derivative_expected.json"));
    let mut reference = Reference::new(&model);
    assert_eq!(states.as_array().unwrap().len(), 12);
    for (i, (s, e)) in states.as_array().unwrap().iter().zip(expected.as_array().unwrap()).enumerate() {
        let (q, qd, qdd, w) = (numbers(&s["q"]), numbers(&s["qd"]), numbers(&s["qdd"]), numbers(&s["w"]));
        let id = reference.inverse_dynamics_derivatives(&q, &qd, &qdd);
        let fd = reference.forward_dynamics_derivatives(&q, &qd, &w).unwrap();
        for (key, got) in [
            ("dtau_dq", &id.dtau_dq),
            ("dtau_dqd", &id.dtau_dqd),
            ("qdd_fd", &fd.qdd),
            ("dqdd_dq", &fd.dqdd_dq),
            ("dqdd_dqd", &fd.dqdd_dqd),
            ("dqdd_dw", &fd.dqdd_dw),
        ] {
            let err = relative(got, &numbers(&e[key]));
            assert!(err <= ROUND_OFF, "state {i}, {key}: relative error {err:e}");
        }
    }
}

fn models() -> Vec<Model> {
    test_models(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/models")), 17, &[0, 2, 4], &[1, 3])
}

/// Column `k` of `df/dx` by the fourth-order central difference, the step `H` relative to
/// `x_k` where it is larger than 1 (rotor inputs are ~1e5).
fn difference(x: &[f64], k: usize, mut f: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let h = H * x[k].abs().max(1.0);
    let at = |s: f64| {
        let mut y = x.to_vec();
        y[k] += s * h;
        y
    };
    let (p1, m1, p2, m2) = (f(&at(1.0)), f(&at(-1.0)), f(&at(2.0)), f(&at(-2.0)));
    (0..p1.len()).map(|i| (8.0 * (p1[i] - m1[i]) - (p2[i] - m2[i])) / (12.0 * h)).collect()
}

/// The row-major `rows x cols` matrix of `cols` columns.
fn matrix(columns: Vec<Vec<f64>>) -> Vec<f64> {
    let rows = columns[0].len();
    (0..rows).flat_map(|r| columns.iter().map(move |c| c[r])).collect()
}

/// `tau + D qd` of the f64 reference.
fn torque(r: &mut Reference, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let damping = r.model().damping();
    r.inverse_dynamics(q, qd, qdd).iter().zip(damping.iter().zip(qd)).map(|(t, (d, v))| t + d * v).collect()
}

/// `B(q) w` of the f64 reference.
fn inputs(model: &Model, q: &[f64], w: &[f64]) -> Vec<f64> {
    let nu = model.nu();
    let mut gw = vec![0.0; 6 * nu];
    allocation(model, [q[3], q[4], q[5]], &mut gw);
    let base = (0..6).map(|r| (0..nu).map(|i| gw[r * nu + i] * w[i]).sum::<f64>());
    base.chain(w[nu..].iter().copied()).collect()
}

#[test]
fn derivatives_match_finite_differences() {
    for model in models() {
        let mut r = Reference::new(&model);
        let (nq, nu) = (model.nq(), model.nu());
        let mut rng = Rng::new(model.hash ^ 5);
        for _ in 0..8 {
            let (q, qd) = random_state(&model, &mut rng, 70f64.to_radians(), 3.0);
            let qdd: Vec<f64> = (0..nq).map(|_| rng.range(-3.0, 3.0)).collect();
            let w: Vec<f64> = (0..nu + nq - 6).map(|k| if k < nu { rng.range(1e4, 3e5) } else { rng.range(-0.5, 0.5) }).collect();
            let id = r.inverse_dynamics_derivatives(&q, &qd, &qdd);
            let fd = r.forward_dynamics_derivatives(&q, &qd, &w).unwrap();
            let check = |name: &str, got: Vec<f64>, want: Vec<f64>| {
                let err = relative(&got, &want);
                assert!(err <= FINITE_DIFFERENCE, "{} {name}: relative error {err:e}", model.name);
            };
            let accel = |r: &mut Reference, q: &[f64], qd: &[f64], w: &[f64]| r.forward_dynamics(q, qd, &inputs(&model, q, w)).unwrap();
            let by = |x: &[f64], f: &mut dyn FnMut(&[f64]) -> Vec<f64>| matrix((0..x.len()).map(|k| difference(x, k, &mut *f)).collect());
            check("dtau_dq", id.dtau_dq, by(&q, &mut |x| torque(&mut r, x, &qd, &qdd)));
            check("dtau_dqd", id.dtau_dqd, by(&qd, &mut |x| torque(&mut r, &q, x, &qdd)));
            check("dqdd_dq", fd.dqdd_dq, by(&q, &mut |x| accel(&mut r, x, &qd, &w)));
            check("dqdd_dqd", fd.dqdd_dqd, by(&qd, &mut |x| accel(&mut r, &q, x, &w)));
            check("dqdd_dw", fd.dqdd_dw, by(&w, &mut |x| accel(&mut r, &q, &qd, x)));
        }
    }
}

#[test]
fn derivatives_obey_their_identities() {
    for model in models() {
        let mut r = Reference::new(&model);
        let (nq, nu) = (model.nq(), model.nu());
        let mut rng = Rng::new(model.hash ^ 9);
        let (q, _) = random_state(&model, &mut rng, 70f64.to_radians(), 3.0);
        let zero = vec![0.0; nq];
        // At rest the Coriolis forces have no slope in qd: what is left is the damping.
        let still = r.inverse_dynamics_derivatives(&q, &zero, &zero);
        let damping = model.damping();
        for (i, d) in damping.iter().enumerate() {
            for k in 0..nq {
                let want = if i == k { *d } else { 0.0 };
                assert!((still.dtau_dqd[i * nq + k] - want).abs() <= 1e-15 * (1.0 + want), "{}: dtau_dqd[{i}][{k}]", model.name);
            }
        }
        // ... and in q only gravity changes: dtau_dq = dg/dq.
        let dg_dq = matrix((0..nq).map(|k| difference(&q, k, |x| r.gravity(x))).collect());
        let err = relative_to(&still.dtau_dq, &dg_dq, model.total_mass() * model.gravity.norm());
        assert!(err <= FINITE_DIFFERENCE, "{}: dtau_dq = dg/dq: {err:e}", model.name);
        // M dqdd_dw = B, with the separate M and G_w.
        let w: Vec<f64> = (0..nu + nq - 6).map(|_| rng.range(1e4, 3e5)).collect();
        let fd = r.forward_dynamics_derivatives(&q, &zero, &w).unwrap();
        let m = r.mass_matrix(&q);
        let cols = w.len();
        for c in 0..cols {
            let e: Vec<f64> = (0..cols).map(|k| f64::from(k == c)).collect();
            let b = inputs(&model, &q, &e);
            let mb: Vec<f64> = (0..nq).map(|i| (0..nq).map(|j| m[i * nq + j] * fd.dqdd_dw[j * cols + c]).sum()).collect();
            let err = relative(&mb, &b);
            assert!(err <= 1e-12, "{}: M dqdd_dw = B, column {c}: {err:e}", model.name);
        }
        let lin = r.linearize(&q, &zero, &w).unwrap();
        let n = 2 * nq;
        assert!((0..nq).all(|i| (0..n).all(|k| lin.a[i * n + k] == f64::from(k == nq + i))), "{}: A's top rows are [0 I]", model.name);
        assert!((0..nq).all(|i| (0..n).all(|k| k < nq || lin.a[(nq + i) * n + k] == fd.dqdd_dqd[i * nq + k - nq])));
    }
}
