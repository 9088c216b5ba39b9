//! The inertia matrix in quasi-velocities by the composite rigid body algorithm
//! (Featherstone 2008, Table 6.2, with a floating base, Sec. 9.2): composite inertias
//! `IC_p += X_i^T IC_i X_i` from the tip; `M_R[i][i] = S_i . IC_i S_i`, the force
//! `F = IC_i S_i` carried to each ancestor gives `M_R[j][i] = S_j . F`, and at the base
//! `(n, f) = F` are the `omega_b` and `u` rows. The base block is the whole robot's
//! inertia about the base origin: `[[Ibar, [h]x], [[h]x^T, m 1]]` in `(omega_b, u)`.
//! An O(n^2) recursion where mass_matrix.rs sums O(n^2) products per body.

use skyarm_spec::Model;
use skyarm_spec::linalg::{Mat3, Scalar};

use super::spatial::Chain;
use crate::sym::Sym;

/// `M_R(q_m)` in the quasi-velocity order `[u, omega_b, qd_m]`, row-major.
pub fn quasi_velocity_mass_matrix(model: &Model) -> Vec<Sym> {
    let n = model.joints.len();
    let nq = 6 + n;
    let chain = Chain::new(model);
    let mut composite = chain.inertias.clone();
    let mut base = chain.base_inertia;
    for i in (0..n).rev() {
        let up = composite[i].in_parent(&chain.transforms[i]);
        if i == 0 {
            base = base.add(&up);
        } else {
            composite[i - 1] = composite[i - 1].add(&up);
        }
    }
    let mut m = vec![Sym::zero(); nq * nq];
    let mut set = |i: usize, j: usize, v: Sym| {
        m[i * nq + j] = v;
        m[j * nq + i] = v;
    };
    let h = Mat3::<Sym>::skew(base.first_moment);
    for r in 0..3 {
        set(r, r, base.mass);
        for c in 0..3 {
            // u rows, omega_b columns: f = m v - h x omega, so df/domega = -[h]x = [h]x^T.
            set(r, 3 + c, h.0[c][r]);
            if c >= r {
                set(3 + r, 3 + c, base.rotational.0[r][c]);
            }
        }
    }
    for (i, body) in composite.iter().enumerate() {
        let mut force = body.apply(chain.subspaces[i]);
        set(6 + i, 6 + i, chain.subspaces[i].dot(force));
        for j in (0..i).rev() {
            force = chain.transforms[j + 1].transpose_apply(force);
            set(6 + j, 6 + i, chain.subspaces[j].dot(force));
        }
        force = chain.transforms[0].transpose_apply(force);
        for r in 0..3 {
            set(r, 6 + i, force.f.0[r]);
            set(3 + r, 6 + i, force.n.0[r]);
        }
    }
    m
}
