//! `skyarm margins` as a value: for a compiled model, a scenario and a controller variant
//! (`skyarm ablate`'s), the hover's linearisation and every error kind's margin.

use serde::Serialize;

use super::{ErrorKind, Hover, Linearization, Margin, margins};
use crate::Scenario;
use crate::experiments::ablate::Variant;
use crate::experiments::setup::{RunOptions, bent_arm, configured, model, start_state};

/// What every margin assumes, printed with them.
pub const ASSUMPTIONS: &str = "Hover at rest (the figure-eight study's start: 1.5 m up, arm bent, the end effector held \
where it is), noise, quantisation and dropouts off; a statement about the loop's fixed point: saturation and \
manoeuvres are not in it (a rotor at its bound there is linearised clamped); each error alone on the nominal plant, the law keeping the nominal model; \
`value`: the smallest magnitude at which the spectral radius of the map over one control period (with the IMU suite, \
one motion-capture interval) reaches 1 (a mode \
growing by e within 10 s); `from_rest`: \
the smallest at which a hover started from rest with the error stops within 1.5 s.";

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub model: String,
    pub variant: String,
    pub assumptions: &'static str,
    pub spectral_radius: f64,
    pub states: usize,
    /// `|F(x) - x|_inf` where the nominal loop is linearised.
    pub residual: f64,
    pub modes: Vec<super::Mode>,
    pub margins: Vec<Margin>,
    pub seconds: f64,
}

/// The scenario a margin is computed in: `scenario` with every random effect off.
pub fn deterministic(mut s: Scenario) -> Scenario {
    s.parameter_errors = false;
    s.quantization = false;
    s.actuation_noise = false;
    s.sensor_noise = false;
    s.sensor_dropouts.clear();
    s
}

/// Why a variant says nothing about the loop at hover, if it does not.
pub fn not_at_hover(variant: &Variant) -> Option<&'static str> {
    match variant.name {
        "no_inertia_redraw" => Some("it changes how plants are drawn, not the loop"),
        "take_off" => Some("it changes the start (a stand), not the loop at hover"),
        "knows_com" => Some("it tells the law each drawn plant's centre of mass; margins hold the law's model fixed"),
        _ => None,
    }
}

/// The nominal hover of `model_name` in `scenario` (made deterministic) with `variant`.
pub fn linearize(model_name: &str, scenario: &Scenario, variant: Option<&Variant>) -> Result<Linearization, String> {
    with_hover(model_name, scenario, variant, |hover| hover.linearize())
}

/// Calls `f` on the nominal hover of `model_name` in `scenario` (made deterministic) with `variant`.
pub fn with_hover<R>(
    model_name: &str,
    scenario: &Scenario,
    variant: Option<&Variant>,
    f: impl FnOnce(&Hover) -> Result<R, String>,
) -> Result<R, String> {
    let mut scenario = deterministic(scenario.clone());
    if let Some(v) = variant {
        if let Some(why) = not_at_hover(v) {
            return Err(format!("variant {}: no margins: {why}", v.name));
        }
        (v.apply)(&mut scenario);
    }
    let p = model(model_name)?;
    let q0 = start_state(&p.model, 1.5, &bent_arm(&p.model));
    let (law, _) = configured(&p, &RunOptions::new(scenario.clone()));
    let hover = Hover {
        nominal: &p.model,
        law,
        scenario,
        plant: p.model.clone(),
        com: [0.0; 3],
        rotor_time_constants: None,
        q0,
        warm: Default::default(),
    };
    f(&hover)
}

/// The report of `model_name` in `scenario` with `variant`, `rotor` standing for the
/// rotors, on `threads` workers.
pub fn report(model_name: &str, scenario: &Scenario, variant: Option<&Variant>, rotor: usize, threads: usize) -> Result<Report, String> {
    let start = std::time::Instant::now();
    with_hover(model_name, scenario, variant, |hover| {
        let nu = hover.nominal.rotors.len();
        if rotor >= nu {
            return Err(format!("--rotor {}: the model has rotors 1 to {nu}", rotor + 1));
        }
        let lin = hover.linearize()?;
        let kinds = ErrorKind::all(hover.nominal.joints.len(), rotor);
        let margins = if lin.spectral_radius >= super::critical_radius(hover.map_period()) {
            kinds
                .iter()
                .map(|k| Margin {
                    kind: k.name(),
                    value: None,
                    from_rest: None,
                    unit: k.unit(),
                    range: 0.0,
                    limited_by: "unstable at nominal".into(),
                })
                .collect()
        } else {
            margins(hover, &kinds, threads)
        };
        Ok(Report {
            model: model_name.into(),
            variant: variant.map_or("shipped", |v| v.name).into(),
            assumptions: ASSUMPTIONS,
            spectral_radius: lin.spectral_radius,
            states: lin.states,
            residual: lin.residual,
            modes: lin.modes,
            margins,
            seconds: start.elapsed().as_secs_f64(),
        })
    })
}

/// The report as a table.
pub fn render(r: &Report) -> String {
    let mut out = format!(
        "{} ({}): spectral radius {:.6} over {} states (residual {:.1e})\n",
        r.model, r.variant, r.spectral_radius, r.states, r.residual
    );
    out += "slowest modes:\n";
    for m in &r.modes {
        out += &format!(
            "  |z| {:.6}  {:>7.3} Hz  damping {:>6.3}  tau {:>8.3} s  {}\n",
            m.modulus,
            m.frequency_hz,
            m.damping_ratio,
            m.time_constant_s,
            moves(m)
        );
    }
    out += &format!("{:<34} {:>12} {:>12} {:>9}  limited by\n", "error", "margin", "from rest", "unit");
    for m in &r.margins {
        let value = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.4}"));
        out += &format!("{:<34} {:>12} {:>12} {:>9}  {}\n", m.kind, value(m.value), value(m.from_rest), m.unit, m.limited_by);
    }
    out += &format!("({:.1} s) {}\n", r.seconds, r.assumptions);
    out
}

fn moves(m: &super::Mode) -> String {
    m.coordinates.iter().take(4).map(|(c, w)| format!("{c} {w:.2}")).collect::<Vec<_>>().join(", ")
}

/// The report's "Stability margins" section: each report's table (markdown), with the
/// command that reproduces it.
pub fn markdown(reports: &[(String, Result<Report, String>)]) -> String {
    let mut out = String::from("## Stability margins at hover\n\n");
    out += "Written by `skyarm margins` (docs/simulation.md, \"Margins\"). ";
    out += ASSUMPTIONS;
    out += "\n\n";
    out + &tables(reports)
}

/// Each report's table (markdown) after the command that reproduces it.
pub fn tables(reports: &[(String, Result<Report, String>)]) -> String {
    let mut out = String::new();
    for (command, r) in reports {
        out += &format!("`{command}`");
        match r {
            Err(e) => out += &format!(": {e}\n\n"),
            Ok(r) => {
                let slowest = r.modes.first().map_or(String::new(), |m| format!("; slowest mode |z| {:.6}, {}", m.modulus, moves(m)));
                out += &format!(": spectral radius {:.6} over {} states{slowest} ({:.0} s)\n\n", r.spectral_radius, r.states, r.seconds);
                out += "| error | margin | from rest | unit | limited by |\n|---|---|---|---|---|\n";
                for m in &r.margins {
                    let value = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.4}"));
                    out += &format!("| {} | {} | {} | {} | {} |\n", m.kind, value(m.value), value(m.from_rest), m.unit, m.limited_by);
                }
                out += "\n";
            }
        }
    }
    out
}
