//! The rotors of a spec: a star or a list, their constants, and whether they can actuate
//! the base in every direction (`G_w(0)` of rank 6).

use std::f64::consts::FRAC_PI_2;

use serde_saphyr::Spanned;

use super::Checker;
use crate::linalg::{Mat3, Vec3, symmetric_eigenvalues};
use crate::model::{Model, Rotor};
use crate::raw::*;

impl Checker<'_> {
    pub(super) fn rotors(&mut self, r: &Spanned<RawRotors>) -> Option<(f64, f64, f64, f64, Vec<Rotor>)> {
        let raw = &r.value;
        let k_f = self.positive(&raw.k_f, "rotors.k_f");
        let k_d = self.non_negative(&raw.k_d, "rotors.k_d");
        let u_min = raw.u_min.as_ref().map_or(0.0, |u| self.non_negative(u, "rotors.u_min"));
        let u_max = raw.u_max.as_ref().map_or(f64::INFINITY, |u| self.positive(u, "rotors.u_max"));
        if let Some(u) = &raw.u_max
            && u_min > u_max
        {
            self.error_at(u.referenced, "rotors.u_max", format!("u_min = {u_min} is greater than u_max = {u_max}"));
        }
        let rotors = match (&raw.star, &raw.list) {
            (Some(star), None) => self.star(star),
            (None, Some(list)) => self.rotor_list(list),
            (Some(star), Some(_)) => {
                self.error_at(star.referenced, "rotors", "give either `star` or `list`, not both".into());
                return None;
            }
            (None, None) => {
                self.error_at(r.referenced, "rotors", "missing the rotor layout: give `star` or `list`".into());
                return None;
            }
        };
        Some((k_f, k_d, u_min, u_max, rotors))
    }
    /// The `star` shorthand of docs/spec.md.
    fn star(&mut self, s: &Spanned<RawStar>) -> Vec<Rotor> {
        let s = &s.value;
        let count = self.positive(&s.count, "rotors.star.count");
        if count.fract() != 0.0 || count > 64.0 {
            self.error_at(s.count.referenced, "rotors.star.count", format!("must be a whole number of rotors from 1 to 64, got {count}"));
            return Vec::new();
        }
        let radius = self.positive(&s.radius, "rotors.star.radius");
        let tilt = self.num(&s.tilt, "rotors.star.tilt");
        if tilt.is_finite() && !(tilt > 0.0 && tilt <= FRAC_PI_2) {
            self.error_at(
                s.tilt.referenced,
                "rotors.star.tilt",
                format!("tilt must be in (0, pi/2] rad, got {tilt} (0 is a coplanar, underactuated rotor set)"),
            );
        }
        let height = s.height.as_ref().map_or(0.0, |h| self.num(h, "rotors.star.height"));
        let phase = s.phase.as_ref().map_or(0.0, |p| self.num(p, "rotors.star.phase"));
        let n = count.max(0.0) as usize;
        (1..=n)
            .map(|i| {
                let beta = (i - 1) as f64 * 2.0 * std::f64::consts::PI / n as f64 + phase;
                let sign = if i % 2 == 1 { 1.0 } else { -1.0 }; // (-1)^(i+1)
                let tilt_rot = Mat3::rotation(0, (sign * tilt).sin(), (sign * tilt).cos());
                let axis = Mat3::rotation(2, beta.sin(), beta.cos()).mul_mat(tilt_rot).column(2);
                Rotor {
                    position: Vec3::new(radius * beta.cos(), radius * beta.sin(), height),
                    axis,
                    spin: -sign,
                    thrust_factor: 1.0,
                    drag_factor: 1.0,
                }
            })
            .collect()
    }
    fn rotor_list(&mut self, list: &Spanned<Vec<Spanned<RawRotor>>>) -> Vec<Rotor> {
        let mut rotors = Vec::new();
        for (i, r) in list.value.iter().enumerate() {
            let field = format!("rotors.list[{i}]");
            let position = self.array::<3>(&r.value.position, &format!("{field}.position"));
            let axis = self.array::<3>(&r.value.axis, &format!("{field}.axis"));
            let spin = self.num(&r.value.spin, &format!("{field}.spin"));
            if spin != 1.0 && spin != -1.0 && spin.is_finite() {
                self.error_at(r.value.spin.referenced, &format!("{field}.spin"), format!("spin must be +1 or -1, got {spin}"));
            }
            let (Some(position), Some(axis)) = (position, axis) else { continue };
            let Some(axis) = Vec3(axis).direction() else {
                self.error_at(r.value.axis.referenced, &format!("{field}.axis"), "thrust axis must not be zero".into());
                continue;
            };
            rotors.push(Rotor { position: Vec3(position), axis, spin, thrust_factor: 1.0, drag_factor: 1.0 });
        }
        rotors
    }
    /// Full actuation: at least six rotors and `G_w` of rank 6 (its rank does not depend on
    /// `eta` away from `cos theta = 0`, since `R_r` and `T(eta)` are invertible there).
    pub(super) fn actuation(&mut self, model: &Model, r: &Spanned<RawRotors>) {
        let at = r.value.star.as_ref().map(|s| s.referenced).or(r.value.list.as_ref().map(|l| l.referenced)).unwrap_or(r.referenced);
        let n = model.nu();
        if n < 6 {
            self.error_at(
                at,
                "rotors",
                format!("{n} rotors cannot produce 6 independent wrench directions: a fully actuated platform needs at least 6"),
            );
            return;
        }
        let singular = allocation_singular_values(model);
        let (min, max) = (singular[0], singular[5]);
        // A rank-deficient G_w has sigma_min at round-off, ~1e-16 sigma_max; a usable design is
        // far above 1e-9 (the Tilt-Hex has ~1e-2).
        if !(min > 1e-9 * max) {
            self.error_at(at, "rotors", format!("the allocation matrix G_w is rank deficient (singular values {min:.3e} .. {max:.3e}): this rotor layout is not fully actuated"));
        }
    }
}

/// Singular values of `G_w(0)`, ascending: square roots of the eigenvalues of `G G^T`.
pub fn allocation_singular_values(model: &Model) -> Vec<f64> {
    let columns: Vec<[f64; 6]> = (0..model.nu())
        .map(|i| {
            let (f, m) = model.body_wrench_per_input(i);
            [f.0[0], f.0[1], f.0[2], m.0[0], m.0[1], m.0[2]]
        })
        .collect();
    let mut gram = [0.0; 36];
    for r in 0..6 {
        for c in 0..6 {
            gram[r * 6 + c] = columns.iter().map(|col| col[r] * col[c]).sum();
        }
    }
    symmetric_eigenvalues(&mut gram, 6).into_iter().map(|l| l.max(0.0).sqrt()).collect()
}
