//! The stability boundary along one error's magnitude: with `rho(m)` the spectral radius of
//! the loop with that error at magnitude `m`, the margin is `m* = min { m in (0, range] :
//! rho(m) >= 1 }`, found by bisection between a stable `m = 0` and an unstable `range` (a
//! loop that fails to linearise counts as unstable). Bisection finds *a* crossing; that it is
//! the first one is an assumption, true where `rho` grows with the error (the tests'
//! flights check it at 0.9 and 1.1 times the margin).

/// How the magnitude is searched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Steps {
    /// Halvings of the range (the margin to `range / 2^n`).
    Halvings(u32),
    /// Whole multiples of a quantum (a delay in control periods).
    Multiples(f64),
}

/// Where the boundary is.
#[derive(Clone, Debug, PartialEq)]
pub enum Boundary<T> {
    UnstableAtNominal,
    /// Stable at every magnitude searched up to `range`.
    BeyondRange,
    /// The smallest unstable magnitude found and the probe's answer there.
    At(f64, T),
}

/// The boundary of `probe` (`(unstable, what)` at a magnitude) over `(0, range]`.
pub fn boundary<T>(range: f64, steps: Steps, mut probe: impl FnMut(f64) -> (bool, T)) -> Boundary<T> {
    if probe(0.0).0 {
        return Boundary::UnstableAtNominal;
    }
    let (top_unstable, mut past) = probe(range);
    if !top_unstable {
        return Boundary::BeyondRange;
    }
    let (mut low, mut high) = (0.0f64, range);
    let mut bisect = |low: &mut f64, high: &mut f64, mid: f64| {
        let (unstable, what) = probe(mid);
        if unstable {
            *high = mid;
            past = what;
        } else {
            *low = mid;
        }
    };
    match steps {
        Steps::Halvings(n) => {
            for _ in 0..n {
                let mid = 0.5 * (low + high);
                bisect(&mut low, &mut high, mid);
            }
        }
        Steps::Multiples(quantum) => {
            while high - low > 1.5 * quantum {
                let mid = (0.5 * (low + high) / quantum).round() * quantum;
                bisect(&mut low, &mut high, mid);
            }
        }
    }
    Boundary::At(high, past)
}

#[cfg(test)]
mod tests {
    use super::super::eigen::eigenvalues;
    use super::*;

    /// The spectral radius of the scalar loop `x_{k+1} = x_k - K x_{k-d}`, a gain `K` and a
    /// delay of `d` periods, through its companion matrix (state `x_k .. x_{k-d}`).
    fn rho(gain: f64, d: usize) -> f64 {
        let n = d + 1;
        let mut a = vec![0.0; n * n];
        a[0] = 1.0;
        a[d] -= gain;
        for i in 1..n {
            a[i * n + i - 1] = 1.0;
        }
        eigenvalues(&a, n).unwrap().iter().fold(0.0f64, |m, z| m.max(z.0.hypot(z.1)))
    }

    /// On the unit circle `z = e^{i w}` the characteristic equation
    /// `z^{d+1} - z^d + K = 0` asks `|1 - z| = K` and `d w + w / 2 - pi / 2 = 0`:
    /// the loop loses stability at `K*(d) = 2 sin(pi / (2 (2 d + 1)))`.
    fn critical_gain(d: usize) -> f64 {
        2.0 * (std::f64::consts::PI / (2.0 * (2.0 * d as f64 + 1.0))).sin()
    }

    #[test]
    fn gain_margin_of_a_delayed_scalar_loop() {
        // At K = 0 the loop is an integrator, |z| = 1: the search starts from a small gain.
        let base = 0.01;
        for d in [1, 2, 5] {
            let found = boundary(1.5, Steps::Halvings(52), |m| (rho(base + m, d) >= 1.0, ()));
            let Boundary::At(m, ()) = found else { panic!("{found:?}") };
            let k = base + m;
            // rho crosses 1 with slope O(1) in K: the bisection's 1.5 / 2^52 and the
            // eigenvalues' round-off (~1e-15) bound the error.
            assert!((k - critical_gain(d)).abs() < 1e-13, "d = {d}: {k} against {}", critical_gain(d));
        }
    }

    #[test]
    fn delay_margin_of_a_scalar_loop() {
        // K = 0.2: K*(7) = 0.209 holds, K*(8) = 0.185 does not: the margin is 8 periods.
        let period = 0.002;
        let found = boundary(40.0 * period, Steps::Multiples(period), |delay| {
            (rho(0.2, (delay / period).round() as usize) >= 1.0, (delay / period).round())
        });
        assert_eq!(found, Boundary::At(8.0 * period, 8.0));
        assert!(rho(0.2, 7) < 1.0 && rho(0.2, 8) > 1.0);
        assert!(critical_gain(7) > 0.2 && critical_gain(8) < 0.2);
        assert_eq!(boundary(1.0, Steps::Halvings(4), |_| (true, ())), Boundary::UnstableAtNominal);
        assert_eq!(boundary(1.0, Steps::Halvings(4), |_| (false, ())), Boundary::BeyondRange);
    }
}
