//! The error kinds a margin is computed for, each applied alone to the nominal plant at a
//! magnitude `m` (the law keeps the nominal model), and the margin of one kind: the boundary
//! of `rho(m) < 1` (search.rs).

use skyarm_spec::linalg::{Mat3, Vec3};

use super::search::{Boundary, Steps, boundary};
use super::{Hover, parallel, workers};

/// One kind of plant error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ErrorKind {
    /// The base's centre of mass off its frame along base axis 0, 1 or 2, towards +1 or -1
    /// of it, m.
    CenterOfMass(usize, i8),
    /// Rotor k moved radially outward in the base's x-y plane, m.
    RotorPlacement(usize),
    /// Rotor k's thrust axis tilted about its radial direction, rad.
    AxisTilt(usize),
    /// Rotor k's `k_f` (and `k_d`, a weaker propeller) scaled by `1 - m`, relative.
    ThrustCoefficient(usize),
    /// The time constant of every rotor (`None`) or of rotor k beyond the scenario's, s; the
    /// margin is the time constant reached.
    RotorTimeConstant(Option<usize>),
    /// The communication delay, s (whole control periods).
    Delay,
    /// The base's inertia tensor scaled by `1 + m`, relative.
    BaseInertia,
    /// The base's inertia tensor scaled by `1 - m` (a base lighter in rotation than the
    /// model: the law's attitude gains act `1 / (1 - m)` times as hard), relative.
    BaseInertiaLoss,
    /// Link k's mass and inertia scaled by `1 + m` (its centre of mass kept), relative.
    LinkInertia(usize),
}

impl ErrorKind {
    /// The kinds `skyarm margins` reports: the centre of mass per axis, rotor 1's placement,
    /// tilt, `k_f` and time constant, every rotor's time constant, the delay, the base's
    /// inertia and each link's. One rotor stands for all: the shipped platforms are
    /// symmetric under their rotors' permutation, and `--rotor` picks another.
    pub fn all(links: usize, rotor: usize) -> Vec<ErrorKind> {
        let mut kinds: Vec<ErrorKind> = (0..3).flat_map(|axis| [1, -1].map(|sign| ErrorKind::CenterOfMass(axis, sign))).collect();
        kinds.extend([
            ErrorKind::RotorPlacement(rotor),
            ErrorKind::AxisTilt(rotor),
            ErrorKind::ThrustCoefficient(rotor),
            ErrorKind::RotorTimeConstant(Some(rotor)),
            ErrorKind::RotorTimeConstant(None),
            ErrorKind::Delay,
            ErrorKind::BaseInertia,
            ErrorKind::BaseInertiaLoss,
        ]);
        kinds.extend((0..links).map(ErrorKind::LinkInertia));
        kinds
    }

    pub fn name(self) -> String {
        match self {
            ErrorKind::CenterOfMass(axis, sign) => {
                format!("center_of_mass_{}{}", if sign > 0 { "+" } else { "-" }, ["x", "y", "z"][axis])
            }
            ErrorKind::RotorPlacement(k) => format!("rotor{}_placement", k + 1),
            ErrorKind::AxisTilt(k) => format!("rotor{}_axis_tilt", k + 1),
            ErrorKind::ThrustCoefficient(k) => format!("rotor{}_thrust_coefficient_loss", k + 1),
            ErrorKind::RotorTimeConstant(None) => "rotor_time_constant".into(),
            ErrorKind::RotorTimeConstant(Some(k)) => format!("rotor{}_time_constant", k + 1),
            ErrorKind::Delay => "delay".into(),
            ErrorKind::BaseInertia => "base_inertia_scale".into(),
            ErrorKind::BaseInertiaLoss => "base_inertia_loss".into(),
            ErrorKind::LinkInertia(k) => format!("link{}_inertia_scale", k + 1),
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            ErrorKind::CenterOfMass(..) | ErrorKind::RotorPlacement(_) => "m",
            ErrorKind::AxisTilt(_) => "rad",
            ErrorKind::RotorTimeConstant(_) | ErrorKind::Delay => "s",
            ErrorKind::ThrustCoefficient(_) | ErrorKind::BaseInertia | ErrorKind::BaseInertiaLoss | ErrorKind::LinkInertia(_) => "relative",
        }
    }

    /// The largest magnitude searched (past it the margin is "beyond"): half the rotors'
    /// reach for lengths, 0.5 rad, half the thrust, a 0.25 s rotor, 0.1 s of delay, three
    /// times the inertia more, 95 % of the base's less.
    fn range(self, hover: &Hover) -> f64 {
        let period = hover.scenario.control_period;
        match self {
            ErrorKind::CenterOfMass(..) | ErrorKind::RotorPlacement(_) => 0.5 * hover.nominal.rotor_reach(),
            ErrorKind::AxisTilt(_) | ErrorKind::ThrustCoefficient(_) => 0.5,
            ErrorKind::RotorTimeConstant(_) => 0.25 - hover.scenario.rotor_time_constant,
            ErrorKind::Delay => (0.1 / period).round() * period,
            ErrorKind::BaseInertia | ErrorKind::LinkInertia(_) => 3.0,
            ErrorKind::BaseInertiaLoss => 0.95,
        }
    }

    fn steps(self, hover: &Hover) -> Steps {
        match self {
            ErrorKind::Delay => Steps::Multiples(hover.scenario.control_period),
            _ => Steps::Halvings(9),
        }
    }

    /// Whether plants of this kind at different magnitudes have loops of one size (a
    /// continuation can carry the state from one to the next): all but the delay, whose
    /// line grows with it.
    fn continuous(self) -> bool {
        self != ErrorKind::Delay
    }

    /// `template` with this error at `m` (at `m = 0` the template itself).
    pub fn apply<'a>(self, template: &Hover<'a>, m: f64) -> Hover<'a> {
        let mut h = template.clone();
        // Another plant: the template's warm-up is not its own.
        h.warm = Default::default();
        let nu = h.plant.rotors.len();
        let lag = h.scenario.rotor_time_constant;
        match self {
            ErrorKind::CenterOfMass(axis, sign) => {
                // The plant written about its true centre of mass, sensed at the frame's origin.
                let mut c = [0.0; 3];
                c[axis] = f64::from(sign) * m;
                crate::perturb::about_com(&mut h.plant, c);
                h.com = c;
            }
            ErrorKind::RotorPlacement(k) => {
                let r = &mut h.plant.rotors[k];
                let [x, y, _] = r.position.0;
                let reach = x.hypot(y).max(f64::MIN_POSITIVE);
                r.position = r.position + Vec3([m * x / reach, m * y / reach, 0.0]);
            }
            ErrorKind::AxisTilt(k) => {
                let r = &mut h.plant.rotors[k];
                let [x, y, _] = r.position.0;
                let radial = Vec3([x, y, 0.0]).scale(1.0 / x.hypot(y).max(f64::MIN_POSITIVE));
                r.axis = rotation(radial, m).mul_vec(r.axis);
            }
            ErrorKind::ThrustCoefficient(k) => {
                let r = &mut h.plant.rotors[k];
                r.thrust_factor *= 1.0 - m;
                r.drag_factor *= 1.0 - m;
            }
            ErrorKind::RotorTimeConstant(rotor) => {
                let mut lags = h.rotor_time_constants.take().unwrap_or_else(|| vec![lag; nu]);
                for (k, l) in lags.iter_mut().enumerate() {
                    if rotor.is_none_or(|r| r == k) {
                        *l += m;
                    }
                }
                h.rotor_time_constants = Some(lags);
            }
            ErrorKind::Delay => h.scenario.delay += m,
            ErrorKind::BaseInertia => h.plant.base_inertia = scaled(h.plant.base_inertia, 1.0 + m),
            ErrorKind::BaseInertiaLoss => h.plant.base_inertia = scaled(h.plant.base_inertia, 1.0 - m),
            ErrorKind::LinkInertia(k) => {
                let j = &mut h.plant.joints[k];
                j.mass *= 1.0 + m;
                j.inertia = scaled(j.inertia, 1.0 + m);
            }
        }
        h
    }
}

/// How far one error kind may go.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Margin {
    pub kind: String,
    /// The smallest magnitude at which the spectral radius of hover reaches 1 (`None`:
    /// stable over the whole range searched, or unstable already at nominal: `limited_by`
    /// says which).
    pub value: Option<f64>,
    /// The smallest magnitude at which a hover started from rest with the error unknown
    /// to the law stops within [`FROM_REST`] s (`None`: none up to `range`, or not even
    /// at nominal). At most `value` where both exist: the transient, not the fixed point,
    /// limits a take-off.
    pub from_rest: Option<f64>,
    pub unit: &'static str,
    pub range: f64,
    /// What goes unstable there: the mode of largest modulus just past the margin, its
    /// frequency and the coordinates it moves most; or why there is no value.
    pub limited_by: String,
}

/// The flight from rest that `Margin::from_rest` asks to survive, s.
pub const FROM_REST: f64 = 1.5;

/// Continuation segments over the whole range, and control periods per segment and at
/// the end: the loop is carried from the nominal hover to the error's magnitude in steps
/// of at most a sixth of the range, so that the fixed point is reached without the
/// transient of a start from rest (which `from_rest` measures apart).
const SEGMENTS: f64 = 6.0;
const SEGMENT_PERIODS: usize = 100;
const FINAL_PERIODS: usize = 250;

/// The linearisation of `hover` with `kind` at `m`, reached by continuation from the loop
/// state `from.1` of the plant at magnitude `from.0`.
fn linearize(hover: &Hover, kind: ErrorKind, from: (f64, &[f64]), m: f64, range: f64) -> Result<super::Linearization, String> {
    if !kind.continuous() || m == 0.0 {
        return kind.apply(hover, m).probe();
    }
    let (m0, start) = from;
    let segments = ((SEGMENTS * (m - m0).abs() / range).ceil() as usize).max(1);
    let mut x = start.to_vec();
    for i in 1..segments {
        x = kind.apply(hover, m0 + (m - m0) * i as f64 / segments as f64).settle_from(&x, SEGMENT_PERIODS)?;
    }
    kind.apply(hover, m).linearize_from(&x, FINAL_PERIODS)
}

/// The linearisation of `hover` with `kind` at `m`, reached by continuation from the
/// nominal hover (what a margin's bisection probes).
pub fn linearize_with(hover: &Hover, kind: ErrorKind, m: f64) -> Result<super::Linearization, String> {
    linearize(hover, kind, (0.0, &hover.warm_up()?), m, kind.range(hover))
}

/// The margin of `kind` for `hover`.
pub fn margin(hover: &Hover, kind: ErrorKind) -> Margin {
    let range = kind.range(hover);
    let critical = super::critical_radius(hover.map_period());
    let base = Margin { kind: kind.name(), value: None, from_rest: None, unit: kind.unit(), range, limited_by: String::new() };
    let start = match hover.warm_up() {
        Ok(x) => x,
        Err(e) => return Margin { limited_by: format!("unstable at nominal: {e}"), ..base },
    };
    // Each probe continues from the last stable one (the bisection's lower end).
    let mut anchor = (0.0, start);
    let found = boundary(range, kind.steps(hover), |m| {
        let lin = linearize(hover, kind, (anchor.0, &anchor.1), m, range);
        let unstable = lin.as_ref().map_or(true, |l| l.spectral_radius >= critical);
        if let (false, Ok(l)) = (unstable, &lin) {
            anchor = (m, l.state.clone());
        }
        (unstable, lin)
    });
    let coarse = match kind.steps(hover) {
        Steps::Halvings(_) => Steps::Halvings(5),
        multiples => multiples,
    };
    let from_rest = match boundary(range, coarse, |m| (kind.apply(hover, m).fly(FROM_REST).1.is_some(), ())) {
        Boundary::At(m, ()) => Some(reached(hover, kind, m)),
        _ => None,
    };
    let base = Margin { from_rest, ..base };
    match found {
        Boundary::UnstableAtNominal => Margin { limited_by: "unstable at nominal".into(), ..base },
        Boundary::BeyondRange => Margin { limited_by: format!("stable over the whole range (0 to {range:.4} {})", kind.unit()), ..base },
        Boundary::At(m, past) => {
            let limited_by = match past.map(|lin| hover.with_modes(lin)) {
                Ok(lin) => lin.modes.first().map_or("no states".into(), |mode| mode.describe()),
                Err(e) => format!("the loop fails to linearise past it: {e}"),
            };
            Margin { value: Some(reached(hover, kind, m)), limited_by, ..base }
        }
    }
}

/// The magnitude `m` as reported: the time constant or delay reached for those kinds.
fn reached(hover: &Hover, kind: ErrorKind, m: f64) -> f64 {
    match kind {
        ErrorKind::RotorTimeConstant(_) => hover.scenario.rotor_time_constant + m,
        ErrorKind::Delay => hover.scenario.delay + m,
        _ => m,
    }
}

/// Every kind's margin on `threads` workers (0: one per core; each linearisation is sequential).
pub fn margins(hover: &Hover, kinds: &[ErrorKind], threads: usize) -> Vec<Margin> {
    // The warm-up once, before the copies share it (a failure is each margin's to report).
    let _ = hover.warm_up();
    // One copy of the loop per worker: the law is `Send`, not `Sync`.
    let copies: Vec<Hover> = (0..workers(threads).min(kinds.len().max(1))).map(|_| hover.clone()).collect();
    parallel(copies, kinds, |hover, &kind| margin(hover, kind))
}

/// The rotation by `angle` about the unit `axis` (Rodrigues: `I + sin K + (1 - cos) K^2`).
fn rotation(axis: Vec3<f64>, angle: f64) -> Mat3<f64> {
    let k = Mat3::skew(axis);
    let (s, c) = angle.sin_cos();
    Mat3::identity() + scaled(k, s) + scaled(k.mul_mat(k), 1.0 - c)
}

fn scaled(m: Mat3<f64>, s: f64) -> Mat3<f64> {
    Mat3(m.0.map(|row| row.map(|x| x * s)))
}
