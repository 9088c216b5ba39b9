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
//!
//! A relative Gaussian on a positive quantity can draw what no body can be: at k = 10 the
//! inertia's sigma is 0.5 and the truncation at 2 sigma reaches 0, at k = 15 below it. An
//! inertia factor is therefore drawn again (like the truncation itself, by rejection) while
//! the body would be unrealizable: its polar moment `J = tr(I) / 2 = int rho |r|^2 dV` must be
//! at least a ball's of the same mass at the density of osmium, the densest element,
//! `J_min = 3/5 m R^2`, `R = (3 m / (4 pi rho_max))^(1/3)`, since packing the mass any closer to
//! the centre of mass than a ball of the highest density is impossible. The bound needs only
//! the body's mass; it removes draws like a 2.3 kg platform with the inertia of a 4 mm ball,
//! and keeps everything a real, however unusual, body could have. `physical: false` draws as
//! the paper's text reads, zero and negative inertias included.
//!
//! Beyond Sec. 4.1, the errors a real platform has besides its masses and lengths, each off
//! by default and on in `scenarios/full_uncertainty.yaml` (docs/simulation.md gives the
//! reasons), drawn from a stream of their own so that turning them on leaves every other
//! draw as it was:
//! - `rotor_time_constant`: each rotor's first-order time constant, relative (the controller
//!   keeps the nominal one); drawn again while below a tenth of nominal (no ESC responds in
//!   2.5 ms when its type is rated at 25);
//! - `thrust_coefficient`, `drag_coefficient`: each rotor's `k_f` and `k_d`, relative
//!   (propellers of one batch differ by a few per cent);
//! - `rotor_axis`: each rotor's thrust axis tilted by two angles about axes normal to it, rad
//!   (motor mounts are not machined exactly);
//! - `center_of_mass`: the base's centre of mass off its frame per axis, as a fraction of the
//!   rotor arm length (battery and payload placement); the controller's model has it at the
//!   frame's origin. The plant is written in centre-of-mass coordinates, every rotor and the
//!   arm's mount moved by `-c`, and the simulator's sensors report the frame's origin
//!   (`Draw::com_offset`);
//! - `joint_offset`: each joint encoder's zero, rad (m for prismatic joints).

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
    /// Redraw inertias no body of the drawn mass can have (see the module's text).
    pub physical: bool,
    /// Relative, per rotor: its time constant, `k_f`, `k_d`.
    pub rotor_time_constant: f64,
    pub thrust_coefficient: f64,
    pub drag_coefficient: f64,
    /// Per rotor, rad: the thrust axis tilted about two axes normal to it.
    pub rotor_axis: f64,
    /// Per axis, as a fraction of the rotor arm length: the base's centre of mass off its frame.
    pub center_of_mass: f64,
    /// Per joint, rad (m): the encoder's zero.
    pub joint_offset: f64,
}

impl Default for ParameterErrors {
    fn default() -> Self {
        ParameterErrors {
            mass: 0.01,
            length: 0.02,
            inertia: 0.05,
            rotor_frame: 0.02,
            rotor_placement: 0.0,
            truncation: 2.0,
            physical: true,
            rotor_time_constant: 0.0,
            thrust_coefficient: 0.0,
            drag_coefficient: 0.0,
            rotor_axis: 0.0,
            center_of_mass: 0.0,
            joint_offset: 0.0,
        }
    }
}

/// The factors drawn for one plant, by parameter.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Draw {
    pub factors: Vec<(String, f64)>,
    /// Inertia draws no body of the drawn mass could have, over all bodies (drawn again
    /// unless `physical` is off).
    pub unrealizable_inertias: usize,
    /// Absolute errors by name (rad or m): rotor axis tilts, the centre-of-mass offset, joint
    /// zeros.
    pub offsets: Vec<(String, f64)>,
    /// Each rotor's time constant relative to the nominal one.
    pub rotor_lag_factors: Vec<f64>,
    /// The base's centre of mass in its frame R, m (the plant is written about it).
    pub com_offset: [f64; 3],
    /// Added to each joint's true value by its encoder.
    pub joint_offsets: Vec<f64>,
}

impl Draw {
    /// Root mean square of `factor - 1` over the parameters whose name starts with `prefix`.
    pub fn rms(&self, prefix: &str) -> f64 {
        let v: Vec<f64> = self.factors.iter().filter(|(n, _)| n.starts_with(prefix)).map(|(_, f)| (f - 1.0).powi(2)).collect();
        if v.is_empty() { 0.0 } else { (v.iter().sum::<f64>() / v.len() as f64).sqrt() }
    }
}

/// The body that drew the smallest inertia factor, and the factor, among drawn `factors`.
pub fn lightest_inertia(factors: &[(String, f64)]) -> Option<(&str, f64)> {
    factors.iter().filter(|(n, _)| n.starts_with("inertia.")).min_by(|a, b| a.1.total_cmp(&b.1)).map(|(n, f)| (n.as_str(), *f))
}

/// Osmium, kg/m^3: no body is denser.
const DENSEST: f64 = 22_590.0;

/// The smallest polar moment about its centre of mass any body of `mass` can have: a ball of
/// the densest element.
pub fn minimum_polar_moment(mass: f64) -> f64 {
    let radius = (3.0 * mass / (4.0 * std::f64::consts::PI * DENSEST)).cbrt();
    0.6 * mass * radius * radius
}

fn polar_moment(inertia: &[[f64; 3]; 3]) -> f64 {
    0.5 * (inertia[0][0] + inertia[1][1] + inertia[2][2])
}

/// Draws factors and keeps what it drew.
struct Drawer<'a> {
    errors: &'a ParameterErrors,
    k: f64,
    draw: Draw,
}

impl Drawer<'_> {
    fn gaussian(&self, sigma: f64, rng: &mut Rng) -> f64 {
        1.0 + self.k * sigma * rng.truncated_gaussian(self.errors.truncation)
    }

    fn factor(&mut self, name: String, sigma: f64, rng: &mut Rng) -> f64 {
        let f = self.gaussian(sigma, rng);
        self.draw.factors.push((name, f));
        f
    }

    /// `k sigma n`, kept under `name` (an absolute error).
    fn offset(&mut self, name: String, sigma: f64, rng: &mut Rng) -> f64 {
        let x = self.k * sigma * rng.truncated_gaussian(self.errors.truncation);
        self.draw.offsets.push((name, x));
        x
    }

    /// An inertia factor, drawn again while the body of `mass` would be unrealizable (only
    /// counted with `physical: false`). A spec's own body below the bound is the user's to
    /// answer for (no check); a bound the truncated distribution cannot reach stops after a
    /// fixed number of tries, at the bound.
    fn inertia(&mut self, name: String, mass: f64, inertia: &[[f64; 3]; 3], rng: &mut Rng) -> f64 {
        let lightest = minimum_polar_moment(mass) / polar_moment(inertia);
        let mut f = self.gaussian(self.errors.inertia, rng);
        let mut tries = 0;
        while lightest < 1.0 && f < lightest {
            self.draw.unrealizable_inertias += 1;
            if !self.errors.physical {
                break;
            }
            tries += 1;
            f = if tries < 1000 { self.gaussian(self.errors.inertia, rng) } else { lightest };
        }
        self.draw.factors.push((name, f));
        f
    }
}

/// A copy of `model` with every parameter perturbed by `k` times the errors.
pub fn perturb(model: &Model, errors: &ParameterErrors, k: f64, rng: &mut Rng) -> (Model, Draw) {
    let mut m = model.clone();
    let mut d = Drawer { errors, k, draw: Draw::default() };
    m.base_mass *= d.factor("mass.base".into(), errors.mass, rng);
    let f = d.inertia("inertia.base".into(), m.base_mass, &m.base_inertia.0, rng);
    m.base_inertia = scale3(m.base_inertia.0, f);
    for (i, j) in m.joints.iter_mut().enumerate() {
        j.mass *= d.factor(format!("mass.link{}", i + 1), errors.mass, rng);
        let f = d.inertia(format!("inertia.link{}", i + 1), j.mass, &j.inertia.0, rng);
        j.inertia = scale3(j.inertia.0, f);
        let (fa, fd) =
            (d.factor(format!("length.a{}", i + 1), errors.length, rng), d.factor(format!("length.d{}", i + 1), errors.length, rng));
        match &mut j.dh {
            Some(dh) => {
                (dh.a, dh.d) = (dh.a * fa, dh.d * fd);
                j.after = dh.transform();
            }
            // A joint in frame form: its origin's offset is the link length, `after` (a
            // rotation unless the joint was merged with fixed ones) is scaled apart.
            None => {
                j.origin.pos = j.origin.pos.scale(fa);
                j.after.pos = j.after.pos.scale(fd);
            }
        }
        for c in 0..3 {
            j.com.0[c] *= d.factor(format!("length.com{}.{c}", i + 1), errors.length, rng);
        }
    }
    for c in 0..3 {
        m.mount.pos.0[c] *= d.factor(format!("length.mount.{c}"), errors.length, rng);
        m.tool.pos.0[c] *= d.factor(format!("length.tool.{c}"), errors.length, rng);
    }
    let frame = d.factor("length.rotor_frame".into(), errors.rotor_frame, rng);
    for (i, r) in m.rotors.iter_mut().enumerate() {
        r.position = r.position.scale(frame);
        if errors.rotor_placement > 0.0 {
            for c in 0..3 {
                r.position.0[c] *= d.factor(format!("length.rotor{}.{c}", i + 1), errors.rotor_placement, rng);
            }
        }
    }
    if realistic(errors) {
        let mut extra = rng.fork(0x5eed);
        let arm = model.rotors.iter().map(|r| r.position.norm()).fold(0.0, f64::max);
        realistic_errors(&mut m, &mut d, arm, &mut extra);
    }
    (m, d.draw)
}

fn realistic(e: &ParameterErrors) -> bool {
    [e.rotor_time_constant, e.thrust_coefficient, e.drag_coefficient, e.rotor_axis, e.center_of_mass, e.joint_offset]
        .iter()
        .any(|&x| x > 0.0)
}

/// The errors beyond Sec. 4.1 (see the module's text), on the already perturbed `m`; `arm`
/// is the nominal rotor arm length (the farthest rotor from the centre of mass).
fn realistic_errors(m: &mut Model, d: &mut Drawer, arm: f64, rng: &mut Rng) {
    let e = *d.errors;
    for i in 0..m.rotors.len() {
        let mut lag = d.gaussian(e.rotor_time_constant, rng);
        for _ in 0..1000 {
            if lag >= 0.1 {
                break;
            }
            lag = d.gaussian(e.rotor_time_constant, rng);
        }
        let lag = lag.max(0.1);
        d.draw.factors.push((format!("rotor_lag.rotor{}", i + 1), lag));
        d.draw.rotor_lag_factors.push(lag);
        let thrust = d.factor(format!("k_f.rotor{}", i + 1), e.thrust_coefficient, rng);
        let drag = d.factor(format!("k_d.rotor{}", i + 1), e.drag_coefficient, rng);
        let (a, b) =
            (d.offset(format!("axis.rotor{}.a", i + 1), e.rotor_axis, rng), d.offset(format!("axis.rotor{}.b", i + 1), e.rotor_axis, rng));
        let r = &mut m.rotors[i];
        r.thrust_factor *= thrust;
        r.drag_factor *= drag;
        let (u, v) = normals(r.axis);
        let tilted = r.axis + u.scale(a) + v.scale(b);
        r.axis = tilted.scale(1.0 / tilted.norm());
    }
    let c: [f64; 3] = core::array::from_fn(|k| d.offset(format!("com.{k}"), e.center_of_mass * arm, rng));
    about_com(m, c);
    d.draw.com_offset = c;
    d.draw.joint_offsets = (0..m.joints.len()).map(|j| d.offset(format!("joint_zero.{}", j + 1), e.joint_offset, rng)).collect();
}

/// `m` written about its base's true centre of mass, `c` from the frame's origin in R: the
/// rotors and the arm's mount moved by `-c` (the plant's coordinates are the centre of
/// mass's; the sensors see the frame at `+c`).
pub(crate) fn about_com(m: &mut Model, c: [f64; 3]) {
    let c = skyarm_spec::linalg::Vec3(c);
    for r in m.rotors.iter_mut() {
        r.position = r.position - c;
    }
    m.mount.pos = m.mount.pos - c;
}

/// Two unit vectors normal to the unit vector `n` and to each other.
fn normals(n: skyarm_spec::linalg::Vec3<f64>) -> (skyarm_spec::linalg::Vec3<f64>, skyarm_spec::linalg::Vec3<f64>) {
    let helper = if n.0[0].abs() < 0.9 { skyarm_spec::linalg::Vec3([1.0, 0.0, 0.0]) } else { skyarm_spec::linalg::Vec3([0.0, 1.0, 0.0]) };
    let u = n.cross(helper);
    let u = u.scale(1.0 / u.norm());
    (u, n.cross(u))
}

fn scale3(a: [[f64; 3]; 3], f: f64) -> skyarm_spec::linalg::Mat3<f64> {
    skyarm_spec::linalg::Mat3(a.map(|row| row.map(|x| x * f)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> Model {
        crate::compiled_model(&skyarm_generated::MODELS[0])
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

    /// The errors beyond Sec. 4.1 come from a stream of their own: turned on, they leave
    /// every Sec. 4.1 factor as it was; each axis stays a unit vector within its truncated
    /// tilt; the centre of mass moves every rotor and the mount by the same offset.
    #[test]
    fn realistic_errors_leave_the_paper_draws_alone() {
        let model = shipped();
        // The full-uncertainty errors without the rotors misplaced one by one (a Sec. 4.1
        // length error of its own), so that each rotor differs from the plain draw by -c alone.
        let full = ParameterErrors { rotor_placement: 0.0, ..crate::Scenario::full_uncertainty().errors };
        let k = 5.0;
        for seed in 0..20 {
            let (plain, plain_draw) = perturb(&model, &ParameterErrors::default(), k, &mut Rng::new(seed));
            let (plant, draw) = perturb(&model, &full, k, &mut Rng::new(seed));
            assert_eq!(&draw.factors[..plain_draw.factors.len()], &plain_draw.factors[..], "seed {seed}");
            assert_eq!(plant.base_mass, plain.base_mass);
            let c = skyarm_spec::linalg::Vec3(draw.com_offset);
            assert!(c.norm() > 0.0 && c.norm() <= 3f64.sqrt() * 2.0 * k * 0.02 * 0.39 + 1e-12, "seed {seed}: {c:?}");
            for (p, q) in plant.rotors.iter().zip(&plain.rotors) {
                assert!((p.axis.norm() - 1.0).abs() < 1e-15);
                let angle = p.axis.cross(q.axis).norm().asin();
                assert!(angle > 0.0 && angle <= 2f64.sqrt() * 2.0 * k * 0.005 + 1e-12, "seed {seed}: tilt {angle}");
                let moved = (q.position - c) - p.position;
                assert!(moved.norm() < 1e-15, "seed {seed}: rotor moved by -c");
                assert!(p.thrust_factor != 1.0 && p.drag_factor != 1.0);
            }
            assert!((plant.mount.pos - (plain.mount.pos - c)).norm() < 1e-15);
            assert_eq!(draw.joint_offsets.len(), model.joints.len());
            assert!(draw.rotor_lag_factors.iter().all(|f| *f >= 0.1 && *f != 1.0));
        }
    }

    #[test]
    fn no_uncertainty_is_the_nominal_model() {
        let model = shipped();
        let (plant, draw) = perturb(&model, &ParameterErrors::default(), 0.0, &mut Rng::new(3));
        assert_eq!(plant, model);
        assert!(draw.factors.iter().all(|(_, f)| *f == 1.0));
    }

    /// A solid ball of the densest element: `m = 4/3 pi R^3 rho`, `J = 3/5 m R^2`. The bound
    /// must return its `J` from its `m` (a cube root and a few products: round-off).
    #[test]
    fn the_bound_is_a_ball_of_osmium() {
        for radius in [0.001, 0.03, 0.5] {
            let mass = 4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius * DENSEST;
            let j = 0.6 * mass * radius * radius;
            assert!((minimum_polar_moment(mass) - j).abs() <= 1e-14 * j, "radius {radius}");
        }
    }

    /// At k = 15 the truncation reaches factor -0.5, so unrealizable draws are common. With
    /// `physical` every body of every plant clears the bound; without, the same streams draw
    /// bodies below it; and a plant that needed no redraw is the same plant either way (the
    /// check takes nothing from the stream).
    #[test]
    fn unrealizable_inertias_are_drawn_again() {
        let model = shipped();
        let literal = ParameterErrors { physical: false, ..ParameterErrors::default() };
        let (mut redrawn, mut kept_below) = (0, 0);
        for seed in 0..200 {
            let (plant, draw) = perturb(&model, &ParameterErrors::default(), 15.0, &mut Rng::new(seed));
            let bodies = std::iter::once((plant.base_mass, plant.base_inertia.0)).chain(plant.joints.iter().map(|j| (j.mass, j.inertia.0)));
            for (mass, inertia) in bodies {
                assert!(polar_moment(&inertia) >= minimum_polar_moment(mass), "seed {seed}");
            }
            let (as_drawn, literal_draw) = perturb(&model, &literal, 15.0, &mut Rng::new(seed));
            let below = std::iter::once((as_drawn.base_mass, as_drawn.base_inertia.0))
                .chain(as_drawn.joints.iter().map(|j| (j.mass, j.inertia.0)))
                .filter(|(mass, inertia)| polar_moment(inertia) < minimum_polar_moment(*mass))
                .count();
            assert_eq!(below, literal_draw.unrealizable_inertias, "seed {seed}: counted as drawn");
            if draw.unrealizable_inertias == 0 {
                assert_eq!(plant, as_drawn, "seed {seed}: no redraw, same plant");
            }
            redrawn += usize::from(draw.unrealizable_inertias > 0);
            kept_below += below;
        }
        assert!(redrawn > 20 && kept_below > 20, "k = 15 must meet the bound often: {redrawn} plants redrawn, {kept_below} bodies kept");
    }
}
