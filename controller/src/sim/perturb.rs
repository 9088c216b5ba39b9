//! Parameter errors of Sec. 4.1: every physical parameter of the plant is the nominal one
//! times `1 + k sigma n`, `n` a standard normal truncated at two standard deviations, with
//! `sigma` by how well the parameter can be measured: masses 0.01, lengths 0.02 (DH `a` and
//! `d`, centres of mass, mount, tool, rotor positions), inertias 0.05 (one factor per body,
//! which keeps each tensor physical). The controller keeps the nominal model.

use skyarm_spec::Model;
use skyarm_spec::sample::Rng;

/// Standard deviations and truncation of the relative errors.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParameterErrors {
    pub mass: f64,
    pub length: f64,
    pub inertia: f64,
    /// Relative error of the rotor positions: a length like the others by default; a frame
    /// machined from CAD is known better, and a scenario may say so.
    pub rotor_position: f64,
    /// In standard deviations.
    pub truncation: f64,
}

impl Default for ParameterErrors {
    fn default() -> Self {
        ParameterErrors { mass: 0.01, length: 0.02, inertia: 0.05, rotor_position: 0.02, truncation: 2.0 }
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
    for (i, r) in m.rotors.iter_mut().enumerate() {
        for c in 0..3 {
            r.position.0[c] *= factor(format!("length.rotor{}.{c}", i + 1), errors.rotor_position, rng);
        }
    }
    (m, draw)
}

fn scale3(a: [[f64; 3]; 3], f: f64) -> skyarm_spec::linalg::Mat3<f64> {
    skyarm_spec::linalg::Mat3(a.map(|row| row.map(|x| x * f)))
}
