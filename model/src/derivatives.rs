//! The forward dynamics' derivatives from the inverse dynamics' (docs/spec.md,
//! "Derivatives"). With `tau(q, qd, qdd) = M qdd + c + g + D qd` and the inputs
//! `w = [u; tau_m]`, `B(q) = [[G_w(eta), 0], [0, I]]`, the forward dynamics
//! `qdd = M^-1 (B w - c - g - D qd)` satisfies `tau(q, qd, qdd(q, qd, w)) = B(q) w`, so
//! (Carpentier and Mansard, RSS 2018, eq. 9)
//!
//! `dqdd_dq = M^-1 (d(B w)/dq - dtau_dq)`, `dqdd_dqd = -M^-1 dtau_dqd`, `dqdd_dw = M^-1 B`,
//!
//! with `dtau` at `qdd = qdd_fd` and `d(B w)/dq` nonzero only in the attitude columns:
//! `d(G_w u)/d eta_j = (dG_w/d eta_j) u`. The generated kernels give `M`, `c + g`, `G_w`,
//! `dG_w/d eta` and `dtau` in closed form; this file factors `M` (Cholesky, `M = L L^T`),
//! forms `M^-1` and multiplies. Fixed sizes, no heap, no panics: a matrix that is not
//! positive definite (a model fault, or f32 round-off on a badly scaled model) gives
//! `false`, never a NaN passed on.
//!
//! The linearization of `x = [q; qd]`, `xdot = [qd; qdd]` is
//! `A = [[0, I], [dqdd_dq, dqdd_dqd]]`, `B = [[0], [dqdd_dw]]`; [`discretize`] gives the
//! map of one semi-implicit Euler step of length `h` (`qd+ = qd + h qdd`, `q+ = q + h qd+`).

// Index loops read like the sums they implement (as in the controller).
#![allow(clippy::needless_range_loop)]

use crate::Real;

/// `dtau_dq`, `dtau_dqd`: entry `[i][k]` is `d tau_i / d q_k` (`d qd_k`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct InverseDynamicsDerivatives<T, const NQ: usize> {
    pub dtau_dq: [[T; NQ]; NQ],
    pub dtau_dqd: [[T; NQ]; NQ],
}

/// `qdd` at `(q, qd, w)` and its partials; `NW = NU + joints` inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct ForwardDynamicsDerivatives<T, const NQ: usize, const NW: usize> {
    pub qdd: [T; NQ],
    pub dqdd_dq: [[T; NQ]; NQ],
    pub dqdd_dqd: [[T; NQ]; NQ],
    pub dqdd_dw: [[T; NW]; NQ],
}

/// `xdot = A x + B w` about a point (continuous time), or `x+ = A x + B w` (discrete), with
/// `x = [q; qd]` (`NX = 2 NQ`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Linearization<T, const NX: usize, const NW: usize> {
    pub a: [[T; NX]; NX],
    pub b: [[T; NW]; NX],
}

impl<T: Real, const NQ: usize> InverseDynamicsDerivatives<T, NQ> {
    pub fn zeros() -> Self {
        InverseDynamicsDerivatives { dtau_dq: [[T::ZERO; NQ]; NQ], dtau_dqd: [[T::ZERO; NQ]; NQ] }
    }
}

impl<T: Real, const NQ: usize, const NW: usize> ForwardDynamicsDerivatives<T, NQ, NW> {
    pub fn zeros() -> Self {
        ForwardDynamicsDerivatives {
            qdd: [T::ZERO; NQ],
            dqdd_dq: [[T::ZERO; NQ]; NQ],
            dqdd_dqd: [[T::ZERO; NQ]; NQ],
            dqdd_dw: [[T::ZERO; NW]; NQ],
        }
    }
}

impl<T: Real, const NX: usize, const NW: usize> Linearization<T, NX, NW> {
    pub fn zeros() -> Self {
        Linearization { a: [[T::ZERO; NX]; NX], b: [[T::ZERO; NW]; NX] }
    }
}

/// What the forward dynamics' derivatives are assembled from, all at one `(q, qd)`.
pub struct DynamicsTerms<'a, T, const NQ: usize, const NU: usize> {
    pub mass_matrix: &'a [[T; NQ]; NQ],
    /// `c + g`.
    pub nonlinear_effects: &'a [T; NQ],
    pub damping: &'a [T; NQ],
    pub qd: &'a [T; NQ],
    pub allocation: &'a [[T; NU]; 6],
    /// `dG_w/d eta_j` stacked: row `6 j + r` is row `r` of `dG_w/d eta_j`.
    pub allocation_derivative: &'a [[T; NU]; 18],
}

/// `out = a b` for `a` `R x K` and `b` `K x C`, row by row (the inner loop runs along a row
/// of `b` and of `out`, contiguous, so it vectorises).
fn multiply<T: Real, const R: usize, const K: usize, const C: usize>(a: &[[T; K]; R], b: &[[T; C]; K], out: &mut [[T; C]; R]) {
    for (out_row, a_row) in out.iter_mut().zip(a) {
        *out_row = [T::ZERO; C];
        for (&aik, b_row) in a_row.iter().zip(b) {
            for (o, &bkj) in out_row.iter_mut().zip(b_row) {
                *o += aik * bkj;
            }
        }
    }
}

/// `qdd` and its partials (the module comment) at the `(q, qd)` of `terms` and the inputs
/// `w`; `rnea_derivatives(qdd, out)` writes `dtau` at that `qdd`. `false` (and `out`
/// unspecified) when `M` is not positive definite.
pub fn forward_dynamics_derivatives<T: Real, const NQ: usize, const NU: usize, const NW: usize>(
    terms: &DynamicsTerms<'_, T, NQ, NU>,
    w: &[T; NW],
    rnea_derivatives: impl FnOnce(&[T; NQ], &mut InverseDynamicsDerivatives<T, NQ>),
    out: &mut ForwardDynamicsDerivatives<T, NQ, NW>,
) -> bool {
    const { assert!(NQ >= 6 && NW == NU + NQ - 6, "w = [u; tau_m]") };
    let Some(inverse) = crate::cholesky::inverse(terms.mass_matrix) else { return false };
    // B w - c - g - D qd.
    let mut rhs = [T::ZERO; NQ];
    for r in 0..NQ {
        let mut s = -terms.nonlinear_effects[r] - terms.damping[r] * terms.qd[r];
        if r < 6 {
            for i in 0..NU {
                s += terms.allocation[r][i] * w[i];
            }
        } else {
            s += w[NU + r - 6];
        }
        rhs[r] = s;
    }
    for (q, row) in out.qdd.iter_mut().zip(&inverse) {
        *q = row.iter().zip(&rhs).fold(T::ZERO, |acc, (&m, &x)| acc + m * x);
    }
    let mut dtau = InverseDynamicsDerivatives::zeros();
    rnea_derivatives(&out.qdd, &mut dtau);
    // d(B w)/dq - dtau_dq, whose first three columns are zero: neither tau nor G_w depends on
    // the base's position (the closed form has no such leaf), so only the rest is multiplied.
    let mut by_q = [[T::ZERO; NQ]; NQ];
    for (row, d) in by_q.iter_mut().zip(&dtau.dtau_dq) {
        for k in 3..NQ {
            row[k] = -d[k];
        }
    }
    for j in 0..3 {
        for r in 0..6 {
            let turn = terms.allocation_derivative[6 * j + r].iter().zip(&w[..NU]).fold(T::ZERO, |acc, (&d, &u)| acc + d * u);
            by_q[r][3 + j] += turn;
        }
    }
    for (out_row, m_row) in out.dqdd_dq.iter_mut().zip(&inverse) {
        *out_row = [T::ZERO; NQ];
        for (&m, b_row) in m_row.iter().zip(&by_q) {
            for k in 3..NQ {
                out_row[k] += m * b_row[k];
            }
        }
    }
    multiply(&inverse, &dtau.dtau_dqd, &mut out.dqdd_dqd);
    for row in out.dqdd_dqd.iter_mut() {
        for x in row.iter_mut() {
            *x = -*x;
        }
    }
    // M^-1 B = [M^-1[:, 0..6] G_w, M^-1[:, 6..]]: B's joint block is the identity.
    for (out_row, m_row) in out.dqdd_dw.iter_mut().zip(&inverse) {
        let mut base = [T::ZERO; NU];
        for (&m, g_row) in m_row[..6].iter().zip(terms.allocation) {
            for (b, &g) in base.iter_mut().zip(g_row) {
                *b += m * g;
            }
        }
        out_row[..NU].copy_from_slice(&base);
        out_row[NU..].copy_from_slice(&m_row[6..]);
    }
    true
}

/// The continuous linearization `A = [[0, I], [dqdd_dq, dqdd_dqd]]`, `B = [[0], [dqdd_dw]]`.
pub fn linearization<T: Real, const NQ: usize, const NX: usize, const NW: usize>(
    f: &ForwardDynamicsDerivatives<T, NQ, NW>,
    out: &mut Linearization<T, NX, NW>,
) {
    const { assert!(NX == 2 * NQ, "x = [q; qd]") };
    *out = Linearization::zeros();
    for i in 0..NQ {
        out.a[i][NQ + i] = T::ONE;
        out.a[NQ + i][..NQ].copy_from_slice(&f.dqdd_dq[i]);
        out.a[NQ + i][NQ..].copy_from_slice(&f.dqdd_dqd[i]);
        out.b[NQ + i] = f.dqdd_dw[i];
    }
}

/// The discrete map of one semi-implicit (symplectic) Euler step of length `h` about the
/// point of `continuous`: `qd+ = qd + h qdd`, `q+ = q + h qd+`, so with
/// `A = [[0, I], [A_q, A_qd]]`, `B = [[0], [B_w]]`
/// `A_d = [[I + h^2 A_q, h (I + h A_qd)], [h A_q, I + h A_qd]]`, `B_d = [[h^2 B_w], [h B_w]]`
/// (exact for that integrator, first order in `h` against the flow).
pub fn discretize<T: Real, const NX: usize, const NW: usize>(continuous: &Linearization<T, NX, NW>, h: T) -> Linearization<T, NX, NW> {
    let mut d = Linearization::zeros();
    discretize_flat(continuous.a.as_flattened(), continuous.b.as_flattened(), NX / 2, h, d.a.as_flattened_mut(), d.b.as_flattened_mut());
    d
}

/// [`discretize`] on row-major slices (`a`: `2 nq x 2 nq`, `b`: `2 nq x nw`, `nw` from
/// `b`'s length), for callers whose sizes are known at run time. Writes `a_out`, `b_out`;
/// slices of other lengths leave them untouched.
pub fn discretize_flat<T: Real>(a: &[T], b: &[T], nq: usize, h: T, a_out: &mut [T], b_out: &mut [T]) {
    let nx = 2 * nq;
    if nx == 0 || a.len() != nx * nx || a_out.len() != a.len() || !b.len().is_multiple_of(nx) || b_out.len() != b.len() {
        return;
    }
    let nw = b.len() / nx;
    for i in 0..nq {
        let (lower, upper) = (nq + i, i);
        for k in 0..nx {
            let identity = if k == lower { T::ONE } else { T::ZERO };
            // Lower rows: qd+ = qd + h qdd.
            a_out[lower * nx + k] = identity + h * a[lower * nx + k];
            // Upper rows: q+ = q + h qd+.
            let q_identity = if k == upper { T::ONE } else { T::ZERO };
            a_out[upper * nx + k] = q_identity + h * a_out[lower * nx + k];
        }
        for c in 0..nw {
            b_out[lower * nw + c] = h * b[lower * nw + c];
            b_out[upper * nw + c] = h * b_out[lower * nw + c];
        }
    }
}

/// A `repr(C)` struct of `T`s alone viewed over a flat slice of exactly its size.
///
/// # Safety
/// `U` must consist of `T`s alone (arrays of `T`), `repr(C)`, with no padding.
unsafe fn view_mut<T, U>(s: &mut [T]) -> Option<&mut U> {
    if core::mem::size_of_val(s) != core::mem::size_of::<U>() || core::mem::align_of::<U>() != core::mem::align_of::<T>() {
        return None;
    }
    // SAFETY: sizes and alignments checked, the layout vouched for by the caller, and every
    // bit pattern of a float is valid.
    Some(unsafe { &mut *(s.as_mut_ptr() as *mut U) })
}

impl<T: Real, const NQ: usize> InverseDynamicsDerivatives<T, NQ> {
    /// `s` (`dtau_dq` then `dtau_dqd`, row-major) as this struct; `None` for another length.
    pub fn from_flat_mut(s: &mut [T]) -> Option<&mut Self> {
        // SAFETY: `repr(C)`, two arrays of `T`.
        unsafe { view_mut(s) }
    }
}

impl<T: Real, const NQ: usize, const NW: usize> ForwardDynamicsDerivatives<T, NQ, NW> {
    /// `s` (`qdd`, `dqdd_dq`, `dqdd_dqd`, `dqdd_dw`, row-major) as this struct.
    pub fn from_flat_mut(s: &mut [T]) -> Option<&mut Self> {
        // SAFETY: `repr(C)`, arrays of `T`.
        unsafe { view_mut(s) }
    }
}

impl<T: Real, const NX: usize, const NW: usize> Linearization<T, NX, NW> {
    /// `s` (`A` then `B`, row-major) as this struct.
    pub fn from_flat_mut(s: &mut [T]) -> Option<&mut Self> {
        // SAFETY: `repr(C)`, two arrays of `T`.
        unsafe { view_mut(s) }
    }
}
