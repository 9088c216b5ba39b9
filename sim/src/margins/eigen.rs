//! The eigenvalues of a small dense real matrix: the eigenvalues a permutation isolates
//! (LAPACK's `gebal`), balancing (Parlett and Reinsch), reduction to upper Hessenberg form by
//! stabilised elementary similarities, and the shifted QR algorithm with Francis double
//! shifts (Wilkinson and Reinsch's `hqr`, as Press et al., "Numerical Recipes", Sec.
//! 11.5-11.6 give it). What `skyarm margins` needs of a closed loop's Jacobian of a few
//! hundred states; eigenvectors come apart (dense.rs).

// Index loops read like the algorithm as published; iterators over two rows at once would not.
#![allow(clippy::needless_range_loop)]

/// Eigenvalues `(re, im)` of the row-major `n x n` matrix `a`, or `None` when the QR
/// iteration does not converge (100 iterations on one eigenvalue) or `a` is not finite.
pub fn eigenvalues(a: &[f64], n: usize) -> Option<Vec<(f64, f64)>> {
    if a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let (mut values, active) = isolate(a, n);
    let mut m: Vec<Vec<f64>> = active.iter().map(|&i| active.iter().map(|&j| a[i * n + j]).collect()).collect();
    balance(&mut m);
    hessenberg(&mut m);
    values.extend(hqr(&mut m)?);
    Some(values)
}

/// The eigenvalues a permutation isolates (LAPACK's `gebal`, job 'P'): a state whose row, or
/// column, has no off-diagonal entry among the states left is a 1 x 1 block of a
/// block-triangular similarity, its diagonal entry an eigenvalue. A closed loop has many:
/// states nobody reads (a delay line's far end, a filter that is off), states set from
/// outside alone. Returns them and the states left.
fn isolate(a: &[f64], n: usize) -> (Vec<(f64, f64)>, Vec<usize>) {
    let mut active: Vec<usize> = (0..n).collect();
    let mut values = Vec::new();
    loop {
        let lone = active.iter().position(|&i| {
            let row = active.iter().all(|&j| j == i || a[i * n + j] == 0.0);
            let column = active.iter().all(|&j| j == i || a[j * n + i] == 0.0);
            row || column
        });
        let Some(p) = lone else { break };
        let i = active.remove(p);
        values.push((a[i * n + i], 0.0));
    }
    (values, active)
}

/// Scales rows and columns by powers of 2 so that each row's and column's norms are close:
/// a similarity that leaves the eigenvalues alone and the round-off of the rest smaller.
fn balance(a: &mut [Vec<f64>]) {
    let n = a.len();
    loop {
        let mut done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += a[j][i].abs();
                r += a[i][j].abs();
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / 2.0;
            while c < g {
                f *= 2.0;
                c *= 4.0;
            }
            g = r * 2.0;
            while c > g {
                f /= 2.0;
                c /= 4.0;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                a[i].iter_mut().for_each(|x| *x /= f);
                a.iter_mut().for_each(|row| row[i] *= f);
            }
        }
        if done {
            return;
        }
    }
}

/// Reduces `a` to upper Hessenberg form by stabilised elementary similarities (`elmhes`).
fn hessenberg(a: &mut [Vec<f64>]) {
    let n = a.len();
    for m in 1..n.saturating_sub(1) {
        let (mut x, mut pivot) = (0.0f64, m);
        for j in m..n {
            if a[j][m - 1].abs() > x.abs() {
                x = a[j][m - 1];
                pivot = j;
            }
        }
        if pivot != m {
            a.swap(pivot, m);
            a.iter_mut().for_each(|row| row.swap(pivot, m));
        }
        if x == 0.0 {
            continue;
        }
        for i in m + 1..n {
            let y = a[i][m - 1] / x;
            if y == 0.0 {
                continue;
            }
            a[i][m - 1] = 0.0;
            for j in m..n {
                a[i][j] -= y * a[m][j];
            }
            for row in a.iter_mut() {
                row[m] += y * row[i];
            }
        }
    }
}

fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 { a.abs() } else { -a.abs() }
}

/// The eigenvalues of an upper Hessenberg matrix (destroyed) by the double-shift QR algorithm
/// (`hqr`), an exceptional shift every 10 iterations on one eigenvalue, `None` after 100.
fn hqr(a: &mut [Vec<f64>]) -> Option<Vec<(f64, f64)>> {
    let n = a.len();
    let mut roots = vec![(0.0, 0.0); n];
    let mut norm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            norm += a[i][j].abs();
        }
    }
    let mut nn = n as isize - 1;
    let mut t = 0.0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let u = nn as usize;
            // The lowest small subdiagonal entry splits the matrix.
            let mut l = u;
            while l >= 1 {
                let mut s = a[l - 1][l - 1].abs() + a[l][l].abs();
                if s == 0.0 {
                    s = norm;
                }
                if a[l][l - 1].abs() + s == s {
                    a[l][l - 1] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[u][u];
            if l == u {
                roots[u] = (x + t, 0.0);
                nn -= 1;
                break;
            }
            let mut y = a[u - 1][u - 1];
            let mut w = a[u][u - 1] * a[u - 1][u];
            if l + 1 == u {
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + sign(z, p);
                    roots[u - 1] = (x + z, 0.0);
                    roots[u] = (if z != 0.0 { x - w / z } else { x + z }, 0.0);
                } else {
                    roots[u - 1] = (x + p, -z);
                    roots[u] = (x + p, z);
                }
                nn -= 2;
                break;
            }
            if its == 100 {
                return None;
            }
            if its > 0 && its % 10 == 0 {
                // An exceptional shift breaks a cycle.
                t += x;
                for i in 0..=u {
                    a[i][i] -= x;
                }
                let s = a[u][u - 1].abs() + a[u - 1][u - 2].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // The shift, and two consecutive small subdiagonal entries to start the step at.
            let mut m = u - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[m][m];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[m + 1][m] + a[m][m + 1];
                q = a[m + 1][m + 1] - z - rr - ss;
                r = a[m + 2][m + 1];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let lhs = a[m][m - 1].abs() * (q.abs() + r.abs());
                let rhs = p.abs() * (a[m - 1][m - 1].abs() + z.abs() + a[m + 1][m + 1].abs());
                if lhs + rhs == rhs {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=u {
                a[i][i - 2] = 0.0;
                if i != m + 2 {
                    a[i][i - 3] = 0.0;
                }
            }
            // The double QR step on rows l..=u and columns m..=u.
            let mut xk = 0.0;
            for k in m..u {
                if k != m {
                    p = a[k][k - 1];
                    q = a[k + 1][k - 1];
                    r = if k + 1 != u { a[k + 2][k - 1] } else { 0.0 };
                    xk = p.abs() + q.abs() + r.abs();
                    if xk != 0.0 {
                        p /= xk;
                        q /= xk;
                        r /= xk;
                    }
                }
                let s = sign((p * p + q * q + r * r).sqrt(), p);
                if s == 0.0 {
                    continue;
                }
                if k == m {
                    if l != m {
                        a[k][k - 1] = -a[k][k - 1];
                    }
                } else {
                    a[k][k - 1] = -s * xk;
                }
                p += s;
                let (xs, ys, zs) = (p / s, q / s, r / s);
                q /= p;
                r /= p;
                for j in k..=u {
                    let mut pp = a[k][j] + q * a[k + 1][j];
                    if k + 1 != u {
                        pp += r * a[k + 2][j];
                        a[k + 2][j] -= pp * zs;
                    }
                    a[k + 1][j] -= pp * ys;
                    a[k][j] -= pp * xs;
                }
                let last = u.min(k + 3);
                for row in a.iter_mut().take(last + 1).skip(l) {
                    let mut pp = xs * row[k] + ys * row[k + 1];
                    if k + 1 != u {
                        pp += zs * row[k + 2];
                        row[k + 2] -= pp * r;
                    }
                    row[k + 1] -= pp * q;
                    row[k] -= pp;
                }
            }
        }
    }
    Some(roots)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        v
    }

    /// A matrix with known eigenvalues (two real, a complex pair, a repeated pair) hidden by an
    /// orthogonal similarity (Givens rotations, whose inverses are their transposes): the QR
    /// algorithm finds them to round-off of the matrix's size (1e-12 here).
    #[test]
    fn finds_known_eigenvalues_through_a_similarity() {
        let n = 6;
        let (r, theta) = (0.9f64, 0.4f64);
        let mut a = vec![0.0; n * n];
        let set = |a: &mut Vec<f64>, i: usize, j: usize, v: f64| a[i * n + j] = v;
        set(&mut a, 0, 0, 0.5);
        set(&mut a, 1, 1, -0.3);
        set(&mut a, 2, 2, r * theta.cos());
        set(&mut a, 2, 3, -r * theta.sin());
        set(&mut a, 3, 2, r * theta.sin());
        set(&mut a, 3, 3, r * theta.cos());
        set(&mut a, 4, 4, 0.2);
        set(&mut a, 5, 5, 0.2);
        // Upper entries make it non-normal.
        for (i, j, v) in [(0, 3, 1.5), (1, 4, -2.0), (2, 5, 0.7), (0, 5, 3.0)] {
            set(&mut a, i, j, v);
        }
        for (p, q, angle) in [(0, 4, 0.3), (1, 5, -0.8), (2, 4, 1.1), (0, 1, 0.6), (3, 5, -0.4)] {
            let (s, c) = f64::sin_cos(angle);
            // A <- G A G^T for the rotation G in the (p, q) plane.
            for j in 0..n {
                let (x, y) = (a[p * n + j], a[q * n + j]);
                a[p * n + j] = c * x - s * y;
                a[q * n + j] = s * x + c * y;
            }
            for i in 0..n {
                let (x, y) = (a[i * n + p], a[i * n + q]);
                a[i * n + p] = c * x - s * y;
                a[i * n + q] = s * x + c * y;
            }
        }
        let got = sorted(eigenvalues(&a, n).unwrap());
        let want = sorted(vec![
            (0.5, 0.0),
            (-0.3, 0.0),
            (r * theta.cos(), r * theta.sin()),
            (r * theta.cos(), -r * theta.sin()),
            (0.2, 0.0),
            (0.2, 0.0),
        ]);
        for (g, w) in got.iter().zip(&want) {
            // The repeated 0.2 is defective-free (diagonal) here: round-off, not its square root.
            assert!((g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12, "{got:?} against {want:?}");
        }
    }

    /// A delay line (a nilpotent chain, each state the previous one's copy) feeding a
    /// rotation block, and a state nobody reads: what a closed loop's Jacobian looks like.
    /// The chain's zeros and the unread state are isolated; the pair is the rotation's.
    #[test]
    fn isolates_delay_lines_and_unread_states() {
        let n = 6;
        let (c, s) = (0.95 * 0.2f64.cos(), 0.95 * 0.2f64.sin());
        let mut a = vec![0.0; n * n];
        // States 0..3: a delay line x0 <- input from state 4, x1 <- x0, x2 <- x1.
        a[4] = 0.3;
        a[n] = 1.0;
        a[2 * n + 1] = 1.0;
        // States 3, 4: a rotation fed by the line's end; state 5 copies 3, nobody reads it.
        a[3 * n + 2] = 0.5;
        a[3 * n + 3] = c;
        a[3 * n + 4] = -s;
        a[4 * n + 3] = s;
        a[4 * n + 4] = c;
        a[5 * n + 3] = 1.0;
        let got = eigenvalues(&a, n).unwrap();
        // Whatever the coupling, the spectrum is the loop's: here the line feeds back through
        // the rotation, so compare against the characteristic polynomial's roots by residual.
        for &(re, im) in &got {
            // det(A - z I) = 0 at each eigenvalue: |det| by Gaussian elimination over C.
            let z = super::super::dense::Complex(re, im);
            let m: Vec<Vec<super::super::dense::Complex>> = (0..n)
                .map(|i| {
                    (0..n).map(|j| super::super::dense::Complex(a[i * n + j], 0.0) - if i == j { z } else { Default::default() }).collect()
                })
                .collect();
            assert!(super::super::dense::determinant(m).norm() < 1e-12, "{re} {im}: {got:?}");
        }
        assert_eq!(got.len(), n);
        assert!(got.iter().any(|&(re, im)| re == 0.0 && im == 0.0), "the unread state's 0: {got:?}");
    }
}
