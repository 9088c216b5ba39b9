//! Parameter errors of Sec. 4.1: every physical parameter of the plant is the nominal one
//! times `1 + k sigma n`, `n` a standard normal truncated at two standard deviations, with
//! `sigma` by how well the parameter can be measured: masses 0.01, lengths 0.02 (DH `a` and
//! `d`, centres of mass, mount, tool, the rotor frame), inertias 0.05 (one factor per body,
//! which keeps each tensor physical). The controller keeps the nominal model.
//!
//! The rotor frame is one length, as in the paper's model, whose allocation `G_w(eta, alpha)`
//! has a single arm length: all rotor positions scale by one factor (a frame built larger or
//! smaller than drawn). Rotors misplaced one by one are a different, harsher error: each
//! misplacement moves the hover thrust off the centre of mass, a constant moment of up to
//! ~1.5 N m at k = 10 that the nominal controller starts without knowing. `rotor_placement`
//! (off by default) adds it, per rotor coordinate, for studies of that case.

use skyarm_spec::Model;
use skyarm_spec::sample::Rng;

/// Standard deviations and truncation of the relative errors.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParameterErrors {
    pub mass: f64,
    pub length: f64,
    pub inertia: f64,
    /// Relative error of the rotor frame's size (one factor on every rotor position).
    pub rotor_frame: f64,
    /// Relative error of each rotor coordinate on its own (rotors misplaced one by one).
    pub rotor_placement: f64,
    /// In standard deviations.
    pub truncation: f64,
}

impl Default for ParameterErrors {
    fn default() -> Self {
        ParameterErrors { mass: 0.01, length: 0.02, inertia: 0.05, rotor_frame: 0.02, rotor_placement: 0.0, truncation: 2.0 }
    }
}

/// The factors drawn for one plant, by parameter.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Draw {
    pub factors: Vec<(String, f64)>,
}

impl Draw {
    /// Root mean square of `factor - 1` over the parameters whose name starts with `prefix`.
    pub fn rms(&self, prefix: &str) -> f64 {
        let v: Vec<f64> = self.factors.iter().filter(|(n, _)| n.starts_with(prefix)).map(|(_, f)| (f - 1.0).powi(2)).collect();
        if v.is_empty() { 0.0 } else { (v.iter().sum::<f64>() / v.len() as f64).sqrt() }
    }
}

/// A copy of `model` with every parameter perturbed by `k` times the errors.
pub fn perturb(model: &Model, errors: &ParameterErrors, k: f64, rng: &mut Rng) -> (Model, Draw) {
    let mut m = model.clone();
    let mut draw = Draw::default();
    let mut factor = |name: String, sigma: f64, rng: &mut Rng| {
        let f = 1.0 + k * sigma * rng.truncated_gaussian(errors.truncation);
        draw.factors.push((name, f));
        f
    };
    m.base_mass *= factor("mass.base".into(), errors.mass, rng);
    let f = factor("inertia.base".into(), errors.inertia, rng);
    m.base_inertia = scale3(m.base_inertia.0, f);
    for (i, j) in m.joints.iter_mut().enumerate() {
        j.mass *= factor(format!("mass.link{}", i + 1), errors.mass, rng);
        let f = factor(format!("inertia.link{}", i + 1), errors.inertia, rng);
        j.inertia = scale3(j.inertia.0, f);
        j.a *= factor(format!("length.a{}", i + 1), errors.length, rng);
        j.d *= factor(format!("length.d{}", i + 1), errors.length, rng);
        for c in 0..3 {
            j.com.0[c] *= factor(format!("length.com{}.{c}", i + 1), errors.length, rng);
        }
    }
    for c in 0..3 {
        m.mount.pos.0[c] *= factor(format!("length.mount.{c}"), errors.length, rng);
        m.tool.pos.0[c] *= factor(format!("length.tool.{c}"), errors.length, rng);
    }
    let frame = factor("length.rotor_frame".into(), errors.rotor_frame, rng);
    for (i, r) in m.rotors.iter_mut().enumerate() {
        r.position = r.position.scale(frame);
        if errors.rotor_placement > 0.0 {
            for c in 0..3 {
                r.position.0[c] *= factor(format!("length.rotor{}.{c}", i + 1), errors.rotor_placement, rng);
            }
        }
    }
    (m, draw)
}

fn scale3(a: [[f64; 3]; 3], f: f64) -> skyarm_spec::linalg::Mat3<f64> {
    skyarm_spec::linalg::Mat3(a.map(|row| row.map(|x| x * f)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> Model {
        skyarm_spec::load(skyarm_generated::MODELS[0].spec_file).unwrap()
    }

    #[test]
    fn the_rotor_frame_scales_as_one_part() {
        let model = shipped();
        let (plant, draw) = perturb(&model, &ParameterErrors::default(), 5.0, &mut Rng::new(3));
        let frame = draw.factors.iter().find(|(n, _)| n == "length.rotor_frame").unwrap().1;
        assert!((frame - 1.0).abs() > 1e-6, "a draw of exactly 1 would not test anything");
        for (p, n) in plant.rotors.iter().zip(&model.rotors) {
            for c in 0..3 {
                // One multiplication: exact up to its rounding.
                assert!((p.position.0[c] - frame * n.position.0[c]).abs() <= 1e-15 * n.position.0[c].abs());
            }
        }
        let misplaced = ParameterErrors { rotor_placement: 0.02, ..ParameterErrors::default() };
        let (plant, _) = perturb(&model, &misplaced, 5.0, &mut Rng::new(3));
        let ratios: Vec<f64> = plant.rotors.iter().zip(&model.rotors).map(|(p, n)| p.position.0[0] / n.position.0[0]).collect();
        assert!(ratios.iter().any(|r| (r - ratios[0]).abs() > 1e-3), "rotors misplaced one by one: {ratios:?}");
    }

    #[test]
    fn no_uncertainty_is_the_nominal_model() {
        let model = shipped();
        let (plant, draw) = perturb(&model, &ParameterErrors::default(), 0.0, &mut Rng::new(3));
        assert_eq!(plant, model);
        assert!(draw.factors.iter().all(|(_, f)| *f == 1.0));
    }
}
