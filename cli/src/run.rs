//! `skyarm run` and `skyarm montecarlo`.

use std::io::IsTerminal;
use std::path::Path;

use skyarm_sim::Scenario;
use skyarm_sim::experiments::montecarlo::{Study, Summary};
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
        if c.cannot_hover > 0 {
            out += &format!(" [{} cannot hover, {} of them unstable]", c.cannot_hover, c.cannot_hover_unstable);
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

/// The study's first unstable trial (of its first seed, at the smallest k, the lowest index)
/// flown again into `out/dir/replay_k{k}_trial{index}/` with its page; the page's path
/// relative to `out`.
fn first_unstable_replay(
    study: &Study,
    trials: &[skyarm_sim::experiments::montecarlo::Trial],
    out: &Path,
    dir: &str,
) -> Result<Option<String>, String> {
    let first = trials
        .iter()
        .filter(|t| !t.stable && t.study_seed == study.seeds[0])
        .min_by(|a, b| a.k.total_cmp(&b.k).then(a.index.cmp(&b.index)));
    let Some(trial) = first else { return Ok(None) };
    let one = Study { conditions: vec![trial.k], seeds: vec![trial.study_seed], ..study.clone() };
    let (run_dir, _, _) = skyarm_sim::experiments::montecarlo::replay(&one, trial.index, &out.join(dir))?.remove(0);
    let page = crate::replay::replay(&run_dir, None, None)?.remove(0);
    Ok(Some(page.strip_prefix(out).unwrap_or(&page).display().to_string()))
}

/// `skyarm montecarlo --replay INDEX`: one trial per condition, recorded with its replay
/// page, and what it did.
pub fn replay(study: &Study, index: usize, dir: &Path) -> Result<(), String> {
    if index >= study.trials {
        return Err(format!("--replay {index}: the study has trials 0 to {}", study.trials - 1));
    }
    for (k, (path, s, draw)) in study.conditions.iter().zip(skyarm_sim::experiments::montecarlo::replay(study, index, dir)?) {
        let outcome = s.stop.as_ref().map_or("stable".to_string(), |(t, why)| format!("{} at t = {t:.3} s", why.label()));
        let lightest = skyarm_sim::perturb::lightest_inertia(&draw.factors);
        crate::replay::replay(&path, None, None)?;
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

/// The main job. `skyarm run`: experiments I and II (figures on the first evaluation seed,
/// the spread over five), and on the first evaluation seed the default study, rotors
/// misplaced one by one, the default's k = 10 and 15 with inertias drawn as the paper's text
/// reads (below k = 10 the truncation keeps every inertia factor above 0.5 and nothing is
/// redrawn), every realistic error, and the paper's controller. `--full`: the default, the
/// full-uncertainty and the paper-controller studies over five evaluation seeds, and the
/// ablations.
/// Trials per condition of each study model (`model-spec/study/`) in `skyarm run --full`.
pub const MODEL_TRIALS: usize = 50;

/// The margins of the shipped controller on every shipped model and of the paper's
/// controller (as written and with `K_N` alone) on the study's, into `out/margins.json`, and
/// the report's section.
/// The study whose failures are set beside the margins: every realistic error with the IMU
/// suite, the study's own sensing (its navigation filter in the linearisation).
const BESIDE: &str = "montecarlo_full_uncertainty";

fn margins_section(out: &Path, threads: usize, beside_trials: &[skyarm_sim::experiments::montecarlo::Trial]) -> Result<String, String> {
    use skyarm_sim::experiments::ablate::VARIANTS;
    use skyarm_sim::margins::report;
    let scenario = Scenario::default();
    let variant = |name: &str| VARIANTS.iter().find(|v| v.name == name);
    let mut runs: Vec<(String, &str, Option<&skyarm_sim::experiments::ablate::Variant>)> =
        ["tilthex_arm2", "tilthex_arm4", "tilthex_arm7_urdf"].iter().map(|m| (format!("skyarm margins --model {m}"), *m, None)).collect();
    for name in ["paper", "paper_with_null_damping"] {
        runs.push((format!("skyarm margins --model tilthex_arm4 --variant {name}"), "tilthex_arm4", variant(name)));
    }
    let reports: Vec<(String, Result<report::Report, String>)> =
        runs.into_iter().map(|(command, model, v)| (command, report::report(model, &scenario, v, 0, threads))).collect();
    let full = Scenario::full_uncertainty();
    let command = "skyarm margins --model tilthex_arm4 --scenario scenarios/full_uncertainty.yaml";
    let beside = report::report("tilthex_arm4", &full, None, 0, threads);
    let mut section = report::markdown(&reports);
    section += &format!(
        "### The study's failures beside the margins

The margins of every realistic error's setting (`{command}`) beside the trials of `{BESIDE}` (the IMU suite's study: the navigation filter linearised with its gains frozen, docs/simulation.md, \"Margins\"): each kind's magnitude as the trial drew it (the largest over the rotors, whose margins are rotor 1's: the platform is symmetric).\n\n"
    );
    match &beside {
        Ok(r) => {
            section += &report::tables(&[(command.to_string(), Ok(r.clone()))]);
            for k in [1.0, 2.0, 5.0] {
                section += &skyarm_sim::margins::beside::table(r, beside_trials, k, full.rotor_time_constant);
                section += "\n";
            }
        }
        Err(e) => section += &format!("`{command}`: {e}\n\n"),
    }
    let envelope = skyarm_sim::margins::envelope::envelope("tilthex_arm4", threads)?;
    section += &skyarm_sim::margins::envelope::markdown(&envelope);
    skyarm_sim::margins::envelope::plot(&envelope, &out.join("envelope.png"))?;
    section += "\n![The delay margin against the rotor time constant](envelope.png)\n";
    let path = out.join("envelope.json");
    let text = serde_json::to_string_pretty(&envelope).map_err(|e| e.to_string())?;
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut reports = reports;
    reports.push((command.to_string(), beside));
    let json: Vec<serde_json::Value> = reports
        .iter()
        .map(|(command, r)| match r {
            Ok(r) => serde_json::json!({ "command": command, "report": r }),
            Err(e) => serde_json::json!({ "command": command, "error": e }),
        })
        .collect();
    let path = out.join("margins.json");
    let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(section)
}

pub fn run_all(out: &Path, trials: usize, threads: usize, full: bool) -> Result<(), String> {
    use skyarm_sim::experiments::{ablate, seeds};
    let start = std::time::Instant::now();
    let command = if full { "skyarm run --full" } else { "skyarm run" };
    let first = seeds::evaluation(1);
    let scenario = Scenario { seed: first[0], ..Scenario::default() };
    let one = paper::experiment1(&out.join("experiment1"), &scenario, "tilthex_arm2")?;
    crate::replay::replay(&out.join("experiment1"), None, None)?;
    eprintln!("experiment I done ({:.1} s)", start.elapsed().as_secs_f64());
    let two = paper::experiment2(&out.join("experiment2"), &scenario, "tilthex_arm2")?;
    crate::replay::replay(&out.join("experiment2"), None, None)?;
    eprintln!("experiment II done ({:.1} s)", start.elapsed().as_secs_f64());
    let spread = paper::across_seeds(&seeds::evaluation(5), &scenario, "tilthex_arm2")?;
    eprintln!("experiments I and II over five seeds done ({:.1} s)", start.elapsed().as_secs_f64());
    let many = if full { seeds::evaluation(5) } else { first.clone() };
    let conditions = Study::default().conditions;
    let make = |scenario: Scenario, seeds: &[u64], conditions: &[f64]| {
        study("tilthex_arm4".into(), trials, conditions.to_vec(), seeds.to_vec(), threads, scenario)
    };
    let mut misplaced = scenario.clone();
    misplaced.errors.rotor_placement = 0.02;
    let mut literal = scenario.clone();
    literal.errors.physical = false;
    let paper = skyarm_sim::ControllerConfig::paper;
    let paper_controller = Scenario { controller: paper(), ..scenario.clone() };
    let full_uncertainty = Scenario::full_uncertainty();
    let mut plan: Vec<(String, String, Study)> = vec![
        ("default: every Sec. 4.1 error".into(), "montecarlo".into(), make(scenario.clone(), &many, &conditions)?),
        (
            "every realistic error (scenarios/full_uncertainty.yaml)".into(),
            "montecarlo_full_uncertainty".into(),
            make(full_uncertainty.clone(), &many, &conditions)?,
        ),
        (
            "every realistic error sensed by differentiation (scenarios/full_uncertainty_differentiated.yaml): the same plants and seeds"
                .into(),
            "montecarlo_full_uncertainty_differentiated".into(),
            make(Scenario::full_uncertainty_differentiated(), &many, &conditions)?,
        ),
        (
            "the paper's controller as written (scenarios/paper_controller.yaml), default errors".into(),
            "montecarlo_paper_controller".into(),
            make(paper_controller, &many, &conditions)?,
        ),
        (
            "rotors misplaced one by one (2 % of each coordinate)".into(),
            "montecarlo_rotors_misplaced".into(),
            make(misplaced, &first, &conditions)?,
        ),
        (
            "the default's k = 10 and 15 with unrealizable inertias kept".into(),
            "montecarlo_literal_inertia".into(),
            make(literal, &first, &[10.0, 15.0])?,
        ),
    ];
    if full {
        // The previous default differs from today's only where velocities are differentiated.
        let previous = Scenario { controller: skyarm_sim::ControllerConfig::previous(), ..Scenario::full_uncertainty_differentiated() };
        let knows_com = Scenario { controller_knows_com: true, ..full_uncertainty.clone() };
        plan.extend([
            (
                "every realistic error sensed by differentiation, the previous default (velocities as differentiated, no estimator)".into(),
                "montecarlo_full_uncertainty_previous".into(),
                make(previous, &many, &conditions)?,
            ),
            (
                "every realistic error, the paper's controller".into(),
                "montecarlo_full_uncertainty_paper".into(),
                make(Scenario { controller: paper(), ..full_uncertainty.clone() }, &many, &conditions)?,
            ),
            (
                "every realistic error, the controller told the base's centre of mass".into(),
                "montecarlo_full_uncertainty_knows_com".into(),
                make(knows_com, &first, &conditions)?,
            ),
        ]);
        let model_conditions = [0.0, 1.0, 2.0, 3.0, 5.0, 10.0];
        for info in skyarm_study_models::MODELS {
            for (who, dir, controller) in [("", "", Default::default()), (", the paper's controller", "_paper", paper())] {
                let s = Scenario { controller, ..scenario.clone() };
                let study = study(info.name.into(), MODEL_TRIALS, model_conditions.to_vec(), first.clone(), threads, s)?;
                plan.push((format!("{}, default errors{who}", info.name), format!("models/{}{dir}", info.name), study));
            }
        }
    }
    let mut studies = Vec::new();
    let mut beside_trials = Vec::new();
    for (title, dir, study) in plan {
        let (summary, trials) = skyarm_sim::experiments::montecarlo::run_study_with_trials(&study, &out.join(&dir), progress())?;
        eprint!("{title}: {}", render_study(&summary));
        let replay = first_unstable_replay(&study, &trials, out, &dir)?;
        if dir == BESIDE {
            beside_trials = trials;
        }
        studies.push(report::Part { title, dir, command: command.into(), summary, replay });
    }
    let ablations =
        if full { Some(ablate::run("tilthex_arm4", trials, &first, threads, &out.join("ablations"), progress())?) } else { None };
    let margins = margins_section(out, threads, &beside_trials)?;
    eprintln!("margins done ({:.1} s)", start.elapsed().as_secs_f64());
    let seconds = start.elapsed().as_secs_f64();
    let contents = report::Contents {
        one: &one,
        two: &two,
        seeds: &spread,
        studies: &studies,
        ablations: ablations.as_ref(),
        margins: &margins,
        command,
        seconds,
    };
    report::write(&out.join("report.md"), &contents)?;
    println!("report: {} (run time {seconds:.1} s)", out.join("report.md").display());
    Ok(())
}
