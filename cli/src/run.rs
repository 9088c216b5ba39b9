//! `skyarm run` and `skyarm montecarlo`.

use std::io::IsTerminal;
use std::path::Path;

use skyarm_sim::Scenario;
use skyarm_sim::experiments::montecarlo::{Study, Summary, run_study};
use skyarm_sim::experiments::{paper, report};

/// A progress bar only where a person watches.
pub fn progress() -> bool {
    std::io::stderr().is_terminal()
}

pub fn study(model: String, trials: usize, k: Vec<f64>, seeds: Vec<u64>, threads: usize, scenario: Scenario) -> Result<Study, String> {
    if seeds.is_empty() {
        return Err("--seed: give at least one seed".into());
    }
    if trials == 0 {
        return Err("--trials must be at least 1".into());
    }
    if let Some(bad) = k.iter().find(|x| !(x.is_finite() && **x >= 0.0 && **x <= 20.0)) {
        return Err(format!("--k: uncertainty factors must be in [0, 20], got {bad}"));
    }
    if k.is_empty() {
        return Err("--k: give at least one uncertainty factor".into());
    }
    Ok(Study { model, trials, conditions: k, seeds, threads, scenario, bounds: Default::default() })
}

pub fn render_study(s: &Summary) -> String {
    let time = if s.seconds > 0.0 { format!(" in {:.1} s", s.seconds) } else { String::new() };
    let seeds = s.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
    let mut out = format!("{}: {} trials per condition and seed (seeds {seeds}){time}\n", s.model, s.trials_per_condition);
    for c in &s.conditions {
        out += &format!("  k = {:>5}: {:>3} unstable of {:>3}", c.k, c.unstable, c.trials);
        if s.seeds.len() > 1 {
            out += &format!(" ({}-{} per seed)", c.unstable_min, c.unstable_max);
        }
        out += &if c.trials > c.unstable {
            let q = &c.rms_position_error_m;
            format!(", RMS error median {:.4} m (q1 {:.4}, q3 {:.4}), max {:.4} m\n", q.median, q.q1, q.q3, c.max_position_error_m.max)
        } else {
            "\n".into()
        };
    }
    out
}

/// `skyarm montecarlo --replay INDEX`: one trial per condition, recorded, and what it did.
pub fn replay(study: &Study, index: usize, dir: &Path) -> Result<(), String> {
    if index >= study.trials {
        return Err(format!("--replay {index}: the study has trials 0 to {}", study.trials - 1));
    }
    for (k, (path, s, draw)) in study.conditions.iter().zip(skyarm_sim::experiments::montecarlo::replay(study, index, dir)?) {
        let outcome = s.stop.as_ref().map_or("stable".to_string(), |(t, why)| format!("{} at t = {t:.3} s", why.label()));
        let lightest = skyarm_sim::perturb::lightest_inertia(&draw.factors);
        println!(
            "k = {k}, trial {index}: {outcome}; position error RMS {:.4} m, max {:.4} m; max tilt {:.3} rad; lightest inertia {}; {}",
            s.rms_position_error,
            s.max_position_error,
            s.max_tilt,
            lightest.map_or("-".to_string(), |(name, f)| format!("{name} x {f:.3}")),
            path.display()
        );
    }
    Ok(())
}

/// Experiments I, II, the default study, the study with rotors misplaced one by one, and the
/// default's k = 10 and 15 with inertias drawn as the paper's text reads (below k = 10 the
/// truncation keeps every inertia factor above 0.5 and nothing is redrawn).
pub fn run_all(out: &Path, trials: usize, threads: usize, _full: bool) -> Result<(), String> {
    let start = std::time::Instant::now();
    let scenario = Scenario::default();
    let one = paper::experiment1(&out.join("experiment1"), &scenario, "tilthex_arm2")?;
    eprintln!("experiment I done ({:.1} s)", start.elapsed().as_secs_f64());
    let two = paper::experiment2(&out.join("experiment2"), &scenario, "tilthex_arm2")?;
    eprintln!("experiment II done ({:.1} s)", start.elapsed().as_secs_f64());
    let default = study("tilthex_arm4".into(), trials, Study::default().conditions, Study::default().seeds, threads, scenario.clone())?;
    let a = run_study(&default, &out.join("montecarlo"), progress())?;
    eprint!("{}", render_study(&a));
    let mut misplaced = scenario.clone();
    misplaced.errors.rotor_placement = 0.02;
    let b = run_study(&Study { scenario: misplaced, ..default.clone() }, &out.join("montecarlo_rotors_misplaced"), progress())?;
    eprint!("rotors misplaced: {}", render_study(&b));
    let mut literal = scenario.clone();
    literal.errors.physical = false;
    let literal = Study { scenario: literal, conditions: vec![10.0, 15.0], ..default };
    let c = run_study(&literal, &out.join("montecarlo_literal_inertia"), progress())?;
    eprint!("inertias as drawn: {}", render_study(&c));
    let seconds = start.elapsed().as_secs_f64();
    report::write(
        &out.join("report.md"),
        &one,
        &two,
        &[
            ("default: every Sec. 4.1 error".into(), "montecarlo".into(), a),
            ("rotors misplaced one by one (2 % of each coordinate)".into(), "montecarlo_rotors_misplaced".into(), b),
            ("the default's k = 10 and 15 with unrealizable inertias kept".into(), "montecarlo_literal_inertia".into(), c),
        ],
        seconds,
    )?;
    println!("report: {} (run time {seconds:.1} s)", out.join("report.md").display());
    Ok(())
}
