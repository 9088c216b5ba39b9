//! Physics identities of the numeric reference on random states of the shipped models and of
//! random specs (prismatic joints, rotated mount and tool, explicit rotor lists, full inertias).
//!
//! Tolerances: identities that hold exactly in exact arithmetic (symmetry, energy, the
//! skew-symmetry of Mdot - 2C, hover, free fall) are checked at 1e-12 relative, ~1e4 ulp of
//! the magnitudes involved, which leaves room for the round-off of a few hundred flops and
//! nothing else. Derivatives are checked against a fourth-order central difference with step
//! h = 1e-3: its truncation error is ~h^4 f^(5)/30 ~ 1e-13 and its round-off ~eps |f| / h ~
//! 1e-13 of the magnitudes here, so 1e-9 relative is a tight bound that any wrong term breaks.

use skyarm_spec::Model;
use skyarm_spec::linalg::Mat3;
use skyarm_spec::reference::{Reference, allocation, cholesky_solve, minimum_norm_inputs};
use skyarm_spec::sample::{Rng, random_spec_text, random_state, test_models};

const EXACT: f64 = 1e-12;
const FINITE_DIFFERENCE: f64 = 1e-9;
const H: f64 = 1e-3;
const STATES: usize = 60;

fn models() -> Vec<Model> {
    test_models(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/models")), 7, &[0, 1, 2, 3, 4], &[1, 3, 6])
}

/// Fourth-order central difference of `f` along `direction` at `x`, stepping `H` along the
/// unit direction so that the truncation error does not grow with the speed.
fn derivative(x: &[f64], direction: &[f64], mut f: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let norm = direction.iter().map(|d| d * d).sum::<f64>().sqrt();
    if norm == 0.0 {
        return vec![0.0; f(x).len()];
    }
    let at = |t: f64| x.iter().zip(direction).map(|(a, d)| a + t * d / norm).collect::<Vec<_>>();
    let (m2, m1, p1, p2) = (f(&at(-2.0 * H)), f(&at(-H)), f(&at(H)), f(&at(2.0 * H)));
    (0..m2.len()).map(|k| norm * (m2[k] - 8.0 * m1[k] + 8.0 * p1[k] - p2[k]) / (12.0 * H)).collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    let scale = max_abs(want).max(max_abs(got)).max(1e-300);
    let err = got.iter().zip(want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err <= tol * scale, "{what}: max error {err:e} > {tol:e} x {scale:e}\n got {got:?}\nwant {want:?}");
}

fn for_each_state(mut check: impl FnMut(&Model, &mut Reference, &[f64], &[f64])) {
    for model in models() {
        let mut reference = Reference::new(&model);
        let mut rng = Rng::new(model.hash);
        for _ in 0..STATES {
            let (q, qd) = random_state(&model, &mut rng, 80f64.to_radians(), 3.0);
            check(&model, &mut reference, &q, &qd);
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_matches_rnea_columns() {
    for_each_state(|model, r, q, _| {
        let n = model.nq();
        let m = r.mass_matrix(q);
        for i in 0..n {
            for j in 0..n {
                assert_eq!(m[i * n + j], m[j * n + i]);
            }
        }
        let mut factor = m.clone();
        let mut rhs = vec![1.0; n];
        cholesky_solve(&mut factor, n, &mut rhs).expect("M positive definite");
        // Pinocchio's check: column k of M is RNEA(q, 0, e_k) - g(q).
        let g = r.gravity(q);
        let zeros = vec![0.0; n];
        for k in 0..n {
            let mut e = zeros.clone();
            e[k] = 1.0;
            let column: Vec<f64> = r.inverse_dynamics(q, &zeros, &e).iter().zip(&g).map(|(a, b)| a - b).collect();
            let want: Vec<f64> = (0..n).map(|i| m[i * n + k]).collect();
            // The subtraction cancels |g| ~ m_total g_0: round-off is relative to it.
            let scale = max_abs(&g).max(max_abs(&want));
            let err = column.iter().zip(&want).fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
            assert!(err <= EXACT * scale, "M column {k} from RNEA: error {err:e}");
        }
    });
}

#[test]
fn kinetic_energy_is_half_qd_m_qd() {
    for_each_state(|model, r, q, qd| {
        let n = model.nq();
        let m = r.mass_matrix(q);
        let quadratic: f64 = (0..n).map(|i| (0..n).map(|j| qd[i] * m[i * n + j] * qd[j]).sum::<f64>()).sum();
        let energy = r.kinetic_energy(q, qd);
        assert_close("kinetic energy", &[0.5 * quadratic], &[energy], EXACT);
    });
}

#[test]
fn gravity_is_gradient_of_potential_energy() {
    for_each_state(|model, r, q, _| {
        let g = r.gravity(q);
        let gradient: Vec<f64> = (0..model.nq())
            .map(|k| {
                let mut e = vec![0.0; model.nq()];
                e[k] = 1.0;
                derivative(q, &e, |x| vec![r.potential_energy(x)])[0]
            })
            .collect();
        assert_close("g = dV/dq", &g, &gradient, FINITE_DIFFERENCE);
    });
}

#[test]
fn mass_matrix_derivative_minus_twice_coriolis_is_skew() {
    for_each_state(|model, r, q, qd| {
        let n = model.nq();
        let m_dot = derivative(q, qd, |x| r.mass_matrix(x));
        let c = r.coriolis(q, qd);
        let m_dot_quadratic: f64 = (0..n).map(|i| (0..n).map(|j| qd[i] * m_dot[i * n + j] * qd[j]).sum::<f64>()).sum();
        let power: f64 = m_dot_quadratic - 2.0 * qd.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>();
        let scale = m_dot_quadratic.abs().max(1.0);
        assert!(power.abs() <= FINITE_DIFFERENCE * scale, "qd^T (Mdot - 2C) qd = {power:e}");
    });
}

fn pose_vector(r: &mut Reference, q: &[f64]) -> Vec<f64> {
    let p = r.end_effector(q);
    p.pos.0.iter().chain(p.rot.0.iter().flatten()).copied().collect()
}

#[test]
fn jacobian_matches_finite_differences_of_the_pose() {
    for_each_state(|model, r, q, _| {
        let n = model.nq();
        let jac = r.jacobian(q);
        let pose = pose_vector(r, q);
        let rot = Mat3([[pose[3], pose[4], pose[5]], [pose[6], pose[7], pose[8]], [pose[9], pose[10], pose[11]]]);
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let d = derivative(q, &e, |x| pose_vector(r, x));
            let r_dot = Mat3([[d[3], d[4], d[5]], [d[6], d[7], d[8]], [d[9], d[10], d[11]]]);
            // [omega]x = Rdot R^T
            let w = r_dot.mul_mat(rot.transpose()).0;
            let want = [d[0], d[1], d[2], w[2][1], w[0][2], w[1][0]];
            let got: Vec<f64> = (0..6).map(|row| jac[row * n + k]).collect();
            assert_close(&format!("J column {k}"), &got, &want, FINITE_DIFFERENCE);
        }
    });
}

#[test]
fn jacobian_dot_matches_finite_differences_of_the_jacobian() {
    for_each_state(|_, r, q, qd| {
        let want = derivative(q, qd, |x| r.jacobian(x));
        let got = r.jacobian_dot(q, qd);
        assert_close("Jdot", &got, &want, FINITE_DIFFERENCE);
    });
}

#[test]
fn hover_inputs_hold_the_robot_still() {
    for_each_state(|model, r, q, _| {
        let (n, nu) = (model.nq(), model.nu());
        let g = r.gravity(q);
        // The minimum-norm inputs that balance gravity.
        let mut gw = vec![0.0; 6 * nu];
        allocation(model, [q[3], q[4], q[5]], &mut gw);
        let u = minimum_norm_inputs(&gw, nu, &g[..6]).unwrap();
        let mut tau: Vec<f64> = (0..6).map(|row| (0..nu).map(|k| gw[row * nu + k] * u[k]).sum()).collect();
        tau.extend_from_slice(&g[6..]);
        assert_close("G_w u = g_base", &tau, &g, EXACT);
        let qdd = r.forward_dynamics(q, &vec![0.0; n], &tau).unwrap();
        // qdd is an acceleration against g ~ 10 m/s^2: compare to that scale.
        assert!(max_abs(&qdd) <= EXACT * 1e2 * 9.81, "hover qdd = {qdd:?}");
    });
}

#[test]
fn without_input_the_robot_falls_at_g() {
    for_each_state(|model, r, q, _| {
        let n = model.nq();
        let qdd = r.forward_dynamics(q, &vec![0.0; n], &vec![0.0; n]).unwrap();
        let mut want = vec![0.0; n];
        want[..3].copy_from_slice(&model.gravity.0);
        let err = qdd.iter().zip(&want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err <= EXACT * 1e2 * 9.81, "free fall qdd = {qdd:?}");
    });
}

#[test]
fn without_joints_the_end_effector_is_mount_then_tool() {
    let mut rng = Rng::new(3);
    let model = skyarm_spec::parse_str(&random_spec_text(&mut rng, "bare", 0), "bare").unwrap();
    let mut r = Reference::new(&model);
    let q = [0.3, -0.2, 1.0, 0.2, -0.4, 1.1];
    let base = r.link_poses(&q)[5];
    let want = base.compose(model.mount).compose(model.tool);
    let got = r.end_effector(&q);
    assert_close("p_e", &got.pos.0, &want.pos.0, EXACT);
    assert_close("R_e", &got.rot.0.concat(), &want.rot.0.concat(), EXACT);
}
