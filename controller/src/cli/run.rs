//! `skyarm run` and `skyarm montecarlo`.

use std::io::IsTerminal;
use std::path::Path;

use crate::experiments::montecarlo::{Study, Summary, run_study};
use crate::experiments::{paper, report};
use crate::sim::Scenario;

/// A progress bar only where a person watches.
pub fn progress() -> bool {
    std::io::stderr().is_terminal()
}

pub fn study(model: String, trials: usize, k: Vec<f64>, seed: u64, threads: usize, scenario: Scenario) -> Result<Study, String> {
    if trials == 0 {
        return Err("--trials must be at least 1".into());
    }
    if let Some(bad) = k.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        return Err(format!("--k: uncertainty factors must be finite and >= 0, got {bad}"));
    }
    if k.is_empty() {
        return Err("--k: give at least one uncertainty factor".into());
    }
    Ok(Study { model, trials, conditions: k, seed, threads, scenario, bounds: Default::default() })
}

pub fn render_study(s: &Summary) -> String {
    let mut out = format!("{}: {} trials per condition in {:.1} s\n", s.model, s.trials_per_condition, s.seconds);
    for c in &s.conditions {
        out += &format!(
            "  k = {:>5}: {:>3} unstable of {:>3}, RMS error median {:.4} m (q1 {:.4}, q3 {:.4}), max {:.4} m\n",
            c.k,
            c.unstable,
            c.trials,
            c.rms_position_error_m.median,
            c.rms_position_error_m.q1,
            c.rms_position_error_m.q3,
            c.max_position_error_m.max
        );
    }
    out
}

/// Experiments I, II, the default study and the study with rotors misplaced one by one.
pub fn run_all(out: &Path, trials: usize, threads: usize) -> Result<(), String> {
    let start = std::time::Instant::now();
    let scenario = Scenario::default();
    let one = paper::experiment1(&out.join("experiment1"), &scenario)?;
    eprintln!("experiment I done ({:.1} s)", start.elapsed().as_secs_f64());
    let two = paper::experiment2(&out.join("experiment2"), &scenario)?;
    eprintln!("experiment II done ({:.1} s)", start.elapsed().as_secs_f64());
    let default = study("tilthex_arm4".into(), trials, Study::default().conditions, Study::default().seed, threads, scenario.clone())?;
    let a = run_study(&default, &out.join("montecarlo"), progress())?;
    eprint!("{}", render_study(&a));
    let mut misplaced = scenario.clone();
    misplaced.errors.rotor_placement = 0.02;
    let b = run_study(&Study { scenario: misplaced, ..default }, &out.join("montecarlo_rotors_misplaced"), progress())?;
    eprint!("rotors misplaced: {}", render_study(&b));
    let seconds = start.elapsed().as_secs_f64();
    report::write(
        &out.join("report.md"),
        &one,
        &two,
        &[("default: every Sec. 4.1 error".into(), a), ("rotors misplaced one by one (2 % of each coordinate)".into(), b)],
        seconds,
    )?;
    println!("report: {} (run time {seconds:.1} s)", out.join("report.md").display());
    Ok(())
}
