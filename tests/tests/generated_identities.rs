//! Physics identities of the generated kernels on their own, without the numeric reference:
//! the generator's recursions (symbolic Newton-Euler and composite inertias) belong to the
//! same family as the reference's RNEA and CRBA, so the kernels are also held to identities
//! that no shared mistake could satisfy. For every compiled model, on random states:
//! `M` symmetric positive definite; `qd^T (Mdot - 2 C) qd = 0` with `Mdot` by finite
//! differences of the generated `M` along `qd`; `J` against finite differences of the
//! generated pose; `Jdot` against finite differences of the generated `J`.
//!
//! Fourth-order central differences with a step of 1e-3 along the unit direction: truncation
//! ~1e-13 and round-off ~1e-13 of the magnitudes involved, hence 1e-9 relative.

use skyarm_generated::{MODELS, ModelInfo};
use skyarm_spec::reference::cholesky_solve;
use skyarm_spec::sample::{Rng, random_state};

const TOLERANCE: f64 = 1e-9;
const H: f64 = 1e-3;

fn all(info: &ModelInfo, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; info.layout().len()];
    (info.f64.evaluate)(q, qd, &mut out).unwrap();
    out
}

fn derivative(info: &ModelInfo, q: &[f64], qd: &[f64], direction: &[f64]) -> Vec<f64> {
    let norm = direction.iter().map(|d| d * d).sum::<f64>().sqrt();
    let at = |t: f64| all(info, &q.iter().zip(direction).map(|(a, d)| a + t * d / norm).collect::<Vec<_>>(), qd);
    let (m2, m1, p1, p2) = (at(-2.0 * H), at(-H), at(H), at(2.0 * H));
    (0..m2.len()).map(|k| norm * (m2[k] - 8.0 * m1[k] + 8.0 * p1[k] - p2[k]) / (12.0 * H)).collect()
}

fn close(what: &str, got: &[f64], want: &[f64]) {
    let scale = want.iter().chain(got).fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    let err = got.iter().zip(want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err <= TOLERANCE * scale, "{what}: {err:e} > {TOLERANCE:e} x {scale:e}");
}

#[test]
fn generated_kernels_obey_the_identities() {
    for info in MODELS {
        let model = skyarm_sim::compiled_model(info);
        let (n, layout) = (info.nq, info.layout());
        let mut rng = Rng::new(info.spec_hash ^ 77);
        for _ in 0..40 {
            let (q, qd) = random_state(&model, &mut rng, 70f64.to_radians(), 3.0);
            let here = all(info, &q, &qd);
            let m = &here[layout.mass_matrix()];
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(m[i * n + j], m[j * n + i], "{}: M not symmetric", info.name);
                }
            }
            let mut factor = m.to_vec();
            let mut rhs = vec![1.0; n];
            cholesky_solve(&mut factor, n, &mut rhs).unwrap_or_else(|e| panic!("{}: M not positive definite: {e}", info.name));
            // qd^T (Mdot - 2C) qd = 0
            let d = derivative(info, &q, &qd, &qd);
            let m_dot = &d[layout.mass_matrix()];
            let c = &here[layout.coriolis()];
            let quad: f64 = (0..n).map(|i| (0..n).map(|j| qd[i] * m_dot[i * n + j] * qd[j]).sum::<f64>()).sum();
            let power = quad - 2.0 * qd.iter().zip(c).map(|(a, b)| a * b).sum::<f64>();
            assert!(power.abs() <= TOLERANCE * quad.abs().max(1.0), "{}: qd^T (Mdot - 2C) qd = {power:e}", info.name);
            // Jdot = d/dt J
            close(&format!("{} Jdot", info.name), &here[layout.jacobian_dot()], &d[layout.jacobian()]);
            // J: linear rows = d p_e / dq_k, angular rows from Rdot R^T
            let jac = &here[layout.jacobian()];
            let r = &here[layout.rotation()];
            for k in 0..n {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                let dk = derivative(info, &q, &qd, &e);
                let (dp, dr) = (&dk[layout.position()], &dk[layout.rotation()]);
                // [omega]x = Rdot R^T: omega_x = (Rdot R^T)[2][1], etc.
                let w = |a: usize, b: usize| (0..3).map(|i| dr[a * 3 + i] * r[b * 3 + i]).sum::<f64>();
                let want = [dp[0], dp[1], dp[2], w(2, 1), w(0, 2), w(1, 0)];
                let got: Vec<f64> = (0..6).map(|row| jac[row * n + k]).collect();
                close(&format!("{} J column {k}", info.name), &got, &want);
            }
        }
    }
}
