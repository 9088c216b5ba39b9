//! The platform's tilt envelope: the largest tilt at which the rotors, within their bounds,
//! still hold the whole robot's weight with no moment,
//!
//! `theta* = min over d of max { theta : G_R u = [R(d, theta)^T m g e_z; 0], u_min <= u <= u_max has a solution }`,
//!
//! `G_R` the allocation in R (column i `[k_f n_i; k_f p_i x n_i + s_i k_d n_i]`, docs/spec.md),
//! `R(d, theta)` the rotation by `theta` about the horizontal direction `d`, `m` the total
//! mass. A tilted base must push sideways in its own frame (`m g sin theta`) to hover; the
//! rotors' tilt gives little lateral force, so past `theta*` the platform cannot hold its
//! position at that attitude whatever the controller asks. H1's barrier (eq. 18) is not put
//! at this tilt (a pole there is too stiff for the delayed loop: docs/simulation.md); it says
//! how far inside it the attitude must be held (`skyarm check` prints it).
//!
//! The arm's own weight moment about R is not included (it depends on the posture); the
//! directions are 72 (5 deg apart), and the bisection resolves `theta*` to 1e-4 rad.

use skyarm_model::Parameters;

use crate::allocation::bounded_inputs;

/// Horizontal directions searched.
const DIRECTIONS: usize = 72;

/// The numbers the envelope needs, for a compiled model's [`Parameters`] or a spec loaded at
/// run time alike (at most 64 rotors, as the allocation).
#[derive(Clone, Copy, Debug)]
pub struct Rotors<'a> {
    pub positions: &'a [[f64; 3]],
    pub axes: &'a [[f64; 3]],
    pub spins: &'a [f64],
    pub k_f: f64,
    pub k_d: f64,
    pub u_min: f64,
    pub u_max: f64,
    /// The whole robot's weight, N.
    pub weight: f64,
}

impl<'a> Rotors<'a> {
    pub fn of<const NQ: usize, const NU: usize>(p: &'a Parameters<NQ, NU>) -> Self {
        Rotors {
            positions: &p.rotor_positions,
            axes: &p.rotor_axes,
            spins: &p.rotor_spins,
            k_f: p.k_f,
            k_d: p.k_d,
            u_min: p.u_min,
            u_max: p.u_max,
            weight: p.total_mass * libm::sqrt(p.gravity.iter().map(|x| x * x).sum::<f64>()),
        }
    }
}

/// `theta*` (rad) of a compiled model.
pub fn tilt_envelope<const NQ: usize, const NU: usize>(p: &Parameters<NQ, NU>) -> f64 {
    envelope(&Rotors::of(p))
}

/// `theta*` (rad), in `[0, pi/2]`; 0 when the rotors cannot hover the robot level (or there
/// are more than 64, or their slices differ in length).
pub fn envelope(r: &Rotors) -> f64 {
    let nu = r.positions.len();
    if nu > 64 || r.axes.len() != nu || r.spins.len() != nu {
        return 0.0;
    }
    let mut g = [0.0; 6 * 64];
    body_allocation(r, &mut g[..6 * nu]);
    let hovers = |d: f64, theta: f64| hovers(r, &g[..6 * nu], d, theta);
    if !hovers(0.0, 0.0) {
        return 0.0;
    }
    (0..DIRECTIONS)
        .map(|k| {
            let d = k as f64 * core::f64::consts::TAU / DIRECTIONS as f64;
            let (mut a, mut b) = (0.0, core::f64::consts::FRAC_PI_2);
            if hovers(d, b) {
                return b;
            }
            while b - a > 1e-4 {
                let m = 0.5 * (a + b);
                if hovers(d, m) { a = m } else { b = m }
            }
            a
        })
        .fold(core::f64::consts::FRAC_PI_2, f64::min)
}

/// Whether the rotors hold the robot's weight with no moment at `theta` about direction `d`.
fn hovers(r: &Rotors, g: &[f64], d: f64, theta: f64) -> bool {
    // R^T e_z for the rotation by theta about k = (cos d, sin d, 0) (Rodrigues, k . e_z = 0).
    let (s, c) = (libm::sin(theta), libm::cos(theta));
    let force = [-libm::sin(d) * s, libm::cos(d) * s, c].map(|x| x * r.weight);
    let wrench = [force[0], force[1], force[2], 0.0, 0.0, 0.0];
    let mut u = [0.0; 64];
    bounded_inputs(g, &wrench, r.u_min, r.u_max, &mut u[..r.positions.len()]) == Ok(0)
}

/// `G_R`, row-major `6 x nu`, into `g`.
fn body_allocation(r: &Rotors, g: &mut [f64]) {
    let nu = r.positions.len();
    for i in 0..nu {
        let (p, n, s) = (r.positions[i], r.axes[i], r.spins[i]);
        let moment = [p[1] * n[2] - p[2] * n[1], p[2] * n[0] - p[0] * n[2], p[0] * n[1] - p[1] * n[0]];
        for a in 0..3 {
            g[a * nu + i] = r.k_f * n[a];
            g[(3 + a) * nu + i] = r.k_f * moment[a] + s * r.k_d * n[a];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Six rotors on a star of radius 0.3 m, each tilted by `tilt` about its arm alternately
    /// (docs/spec.md's `rotors.star`), 2 kg, thrust within `[0, u_max]`.
    fn star(tilt: f64, u_max: f64) -> Parameters<6, 6> {
        let mut p = Parameters::<6, 6> {
            gravity: [0.0, 0.0, -9.81],
            base_mass: 2.0,
            base_com: [0.0; 3],
            total_mass: 2.0,
            damping: [0.0; 6],
            limits: [None; 6],
            k_f: 1e-5,
            k_d: 1e-7,
            u_min: 0.0,
            u_max,
            rotor_positions: [[0.0; 3]; 6],
            rotor_axes: [[0.0; 3]; 6],
            rotor_spins: [0.0; 6],
        };
        for i in 0..6 {
            let beta = i as f64 * core::f64::consts::TAU / 6.0;
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let (sb, cb, st, ct) = (libm::sin(beta), libm::cos(beta), libm::sin(sign * tilt), libm::cos(sign * tilt));
            p.rotor_positions[i] = [0.3 * cb, 0.3 * sb, 0.0];
            // Rz(beta) Rx(tilt) e_z.
            p.rotor_axes[i] = [sb * st, -cb * st, ct];
            p.rotor_spins[i] = -sign;
        }
        p
    }

    /// A flat star (no lateral force) cannot tilt at all; more tilt or more thrust widens the
    /// envelope; rotors too weak to lift the robot give 0; the envelope is where hovering stops:
    /// just inside it every direction hovers, just outside one does not.
    #[test]
    fn grows_with_the_rotors_tilt_and_thrust() {
        let hover = 2.0 * 9.81 / 6.0 / 1e-5;
        let (narrow, wide, stronger) =
            (tilt_envelope(&star(0.2, 2.0 * hover)), tilt_envelope(&star(0.4, 2.0 * hover)), tilt_envelope(&star(0.2, 4.0 * hover)));
        assert!(narrow > 0.05 && wide > narrow && stronger > narrow, "{narrow} {wide} {stronger}");
        assert!(tilt_envelope(&star(1e-9, 2.0 * hover)) < 1e-3);
        assert_eq!(tilt_envelope(&star(0.2, 0.9 * hover)), 0.0);
        let p = star(0.2, 2.0 * hover);
        let r = Rotors::of(&p);
        let mut g = [0.0; 36];
        body_allocation(&r, &mut g);
        let directions = (0..720).map(|k| k as f64 * core::f64::consts::TAU / 720.0);
        assert!(directions.clone().all(|d| hovers(&r, &g, d, narrow - 1e-3)), "inside the envelope every direction hovers");
        // The search's 72 directions may miss the worst by a little: 0.01 rad out, one fails.
        assert!(directions.clone().any(|d| !hovers(&r, &g, d, narrow + 1e-2)), "outside it one does not");
    }
}
