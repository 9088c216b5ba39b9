//! The paper's Fig. 7 explained: under which plant the paper's controller holds hover. The
//! paper reports no unstable trial up to k = 10; on this project's plant (25 ms rotors, 4 ms
//! delay) its controller as written loses every trial even at k = 0. Its hover's spectral
//! radius over a grid of rotor time constants and delays, as written and with the
//! self-motion damping `K_N` alone, and the delay margin against the rotor time constant of
//! that and of the shipped controller, say which plant its result needs.

use serde::Serialize;

use super::report::with_hover;
use super::{ErrorKind, critical_radius, margin, parallel, workers};
use crate::Scenario;
use crate::experiments::ablate::VARIANTS;

/// The grid: rotor time constants and delays, s.
pub const TIME_CONSTANTS: [f64; 5] = [0.001, 0.005, 0.01, 0.025, 0.05];
pub const DELAYS: [f64; 5] = [0.0, 0.002, 0.004, 0.01, 0.02];
/// The rotor time constants of the delay-margin curves, s.
pub const CURVE: [f64; 8] = [0.001, 0.005, 0.01, 0.015, 0.025, 0.035, 0.05, 0.075];
/// The variants compared: the paper's as written, with `K_N` alone, the shipped controller.
pub const VARIANT_NAMES: [&str; 3] = ["paper", "paper_with_null_damping", "shipped"];

#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    pub rotor_time_constant: f64,
    pub delay: f64,
    /// The spectral radius of each of `VARIANT_NAMES` (`None`: it did not linearise).
    pub spectral_radius: Vec<Option<f64>>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Envelope {
    pub model: String,
    pub variants: Vec<&'static str>,
    /// The spectral radius at which a mode grows by e within 10 s.
    pub critical: f64,
    pub cells: Vec<Cell>,
    /// Per rotor time constant, each variant's delay margin, s (`None`: unstable without
    /// delay, or beyond 0.1 s).
    pub delay_margins: Vec<(f64, Vec<Option<f64>>)>,
}

fn scenario(rotor_time_constant: f64, delay: f64) -> Scenario {
    Scenario { rotor_time_constant, delay, ..Scenario::default() }
}

fn variant(name: &str) -> Option<&'static crate::experiments::ablate::Variant> {
    VARIANTS.iter().find(|v| v.name == name && name != "shipped")
}

/// The envelope of `model`, the grid's cells spread over `threads` workers (0: one per core).
pub fn envelope(model: &str, threads: usize) -> Result<Envelope, String> {
    let jobs: Vec<(f64, f64)> = TIME_CONSTANTS.iter().flat_map(|&t| DELAYS.iter().map(move |&d| (t, d))).collect();
    let cells = parallel(vec![(); workers(threads)], &jobs, |_, &(t, d)| Cell {
        rotor_time_constant: t,
        delay: d,
        spectral_radius: VARIANT_NAMES
            .iter()
            .map(|name| with_hover(model, &scenario(t, d), variant(name), |h| h.spectral_radius()).ok())
            .collect(),
    });
    let delay_margins = parallel(vec![(); workers(threads)], &CURVE, |_, &t| {
        let margins = VARIANT_NAMES
            .iter()
            .map(|name| with_hover(model, &scenario(t, 0.0), variant(name), |h| Ok(margin(h, ErrorKind::Delay).value)).ok().flatten())
            .collect();
        (t, margins)
    });
    Ok(Envelope {
        model: model.into(),
        variants: VARIANT_NAMES.to_vec(),
        critical: critical_radius(Scenario::default().control_period),
        cells,
        delay_margins,
    })
}

/// The report's tables: the grid (the spectral radius, bold where a mode grows by e within
/// 10 s) and the delay margins.
pub fn markdown(e: &Envelope) -> String {
    let mut out = format!(
        "### Under which plant the paper's controller hovers ({})\n\nThe hover's spectral radius (one control period, 2 ms) of the paper's controller as written / with `K_N = 16` alone / the shipped controller, over the rotors' time constant and the delay (every other effect off; the shipped rotor lead keeps its 25 ms, the paper's controller has none); marked `*` where a mode grows by e within 10 s (`|z| >= {:.6}`).\n\n",
        e.model, e.critical
    );
    out += "| rotor time constant \\ delay |";
    for d in DELAYS {
        out += &format!(" {:.0} ms |", d * 1e3);
    }
    out += "\n|---|";
    out += &"---|".repeat(DELAYS.len());
    out += "\n";
    for t in TIME_CONSTANTS {
        out += &format!("| {:.0} ms |", t * 1e3);
        for d in DELAYS {
            let cell = e.cells.iter().find(|c| c.rotor_time_constant == t && c.delay == d);
            let values: Vec<String> = cell.map_or(Vec::new(), |c| {
                c.spectral_radius
                    .iter()
                    .map(|r| match r {
                        Some(r) if *r >= e.critical => format!("{r:.5}*"),
                        Some(r) => format!("{r:.5}"),
                        None => "-".into(),
                    })
                    .collect()
            });
            out += &format!(" {} |", values.join(" / "));
        }
        out += "\n";
    }
    out += "\nThe delay margin (s) against the rotor time constant, without other errors (`-`: unstable without delay):\n\n| rotor time constant |";
    for v in &e.variants {
        out += &format!(" {v} |");
    }
    out += "\n|---|";
    out += &"---|".repeat(e.variants.len());
    out += "\n";
    for (t, margins) in &e.delay_margins {
        out += &format!("| {:.0} ms |", t * 1e3);
        for m in margins {
            out += &format!(" {} |", m.map_or("-".into(), |m| format!("{m:.3}")));
        }
        out += "\n";
    }
    out
}

/// The delay margins against the rotor time constant, one curve per variant.
pub fn plot(e: &Envelope, path: &std::path::Path) -> Result<(), String> {
    use crate::experiments::plot::{Panel, Series, panels};
    let series = e
        .variants
        .iter()
        .enumerate()
        .map(|(i, v)| Series {
            label: (*v).into(),
            points: e.delay_margins.iter().filter_map(|(t, m)| m[i].map(|m| (t * 1e3, m * 1e3))).collect(),
        })
        .collect();
    let panel = Panel {
        title: format!("{}: the delay at which hover is lost", e.model),
        x_label: "rotor time constant (ms)".into(),
        y_label: "delay margin (ms)".into(),
        series,
    };
    panels(path, "Under which plant the paper's controller hovers", &[panel], 1)
}
