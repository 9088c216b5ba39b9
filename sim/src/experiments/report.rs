//! `results/report.md`: every experiment's figures beside the paper's.

use std::fmt::Write as _;

use super::ablate::Ablations;
use super::montecarlo::Summary;
use super::paper::{Outcome, SeedOutcome};

fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// A Monte Carlo study of the report: its title, directory (relative to the report), the
/// command that wrote it and its summary.
pub struct Part {
    pub title: String,
    pub dir: String,
    pub command: String,
    pub summary: Summary,
    /// The replay page of the study's first unstable trial (relative to the report), if any.
    pub replay: Option<String>,
}

/// Everything the report shows.
pub struct Contents<'a> {
    pub one: &'a Outcome,
    pub two: &'a Outcome,
    /// Experiments I and II on several scenario seeds.
    pub seeds: &'a [SeedOutcome],
    pub studies: &'a [Part],
    pub ablations: Option<&'a Ablations>,
    /// The "Stability margins" section (`margins::report::markdown`).
    pub margins: &'a str,
    /// The command that wrote the report (`skyarm run` or `skyarm run --full`).
    pub command: &'a str,
    pub seconds: f64,
}

/// The report of experiments I, II and III.
pub fn write(path: &std::path::Path, c: &Contents) -> Result<(), String> {
    let (one, seconds) = (c.one, c.seconds);
    let mut r = String::new();
    let _ = writeln!(r, "# skyarm: the paper's experiments\n");
    let _ = writeln!(
        r,
        "Ryll et al., IFAC SYROCO 2018, Sec. 5, reproduced by `{}` in {seconds:.0} s (simulation and figures). Every Sec. 4.1 effect is on at k = {} (scenario seed {}, an evaluation seed: docs/simulation.md names the seeds tuning used): parameter errors, {} ms delay, quantised commands, actuation and sensor noise, first-order rotor dynamics. All errors are measured on the plant (the perturbed model), not on the controller's belief.\n",
        c.command, one.with.uncertainty_k, one.with.seed, 4
    );
    experiment_one(&mut r, c.one);
    experiment_two(&mut r, c.two);
    if !c.seeds.is_empty() {
        seeds_table(&mut r, c.seeds);
    }
    if let Some(table) = targets(c) {
        r += &table;
    }
    for part in c.studies {
        study(&mut r, part);
    }
    if let Some(a) = c.ablations {
        ablations(&mut r, a);
    }
    r += c.margins;
    std::fs::write(path, r).map_err(|e| format!("{}: {e}", path.display()))
}

/// One row of an experiment's table: the quantity, the paper's figure, with and without the
/// objective.
fn row(r: &mut String, name: &str, paper: &str, a: String, b: String) {
    let _ = writeln!(r, "| {name} | {paper} | {a} | {b} |");
}

/// `(stopped: why)` after a run's figure, when it stopped.
fn stop(o: &super::paper::Metrics) -> String {
    o.stop.clone().map_or(String::new(), |s| format!(" (stopped: {s})"))
}

/// Experiment I's section: the table against the paper, the single-precision run, figures.
fn experiment_one(r: &mut String, one: &Outcome) {
    let _ = writeln!(r, "## Experiment I: full turn of the end-effector in place (tilthex_arm2)\n");
    let _ = writeln!(r, "| | paper | skyarm with H1 | skyarm without H1 |\n|---|---|---|---|");
    row(
        r,
        "max position error",
        "< 0.02 m",
        format!("{:.4} m", one.with.max_position_error_m),
        format!("{:.4} m{}", one.without.max_position_error_m, stop(&one.without)),
    );
    row(
        r,
        "max orientation error",
        "small (Fig. 4c)",
        format!("{:.2} deg", deg(one.with.max_orientation_error_rad)),
        format!("{:.2} deg", deg(one.without.max_orientation_error_rad)),
    );
    row(
        r,
        "max platform tilt",
        "small (Fig. 4d)",
        format!("{:.2} deg", deg(one.with.max_platform_tilt_rad)),
        format!("{:.2} deg", deg(one.without.max_platform_tilt_rad)),
    );
    row(
        r,
        "rotor speeds",
        "bounded (Fig. 4f)",
        format!("{:.0} .. {:.0} rad/s", one.with.min_rotor_speed_rad_s, one.with.max_rotor_speed_rad_s),
        format!("{:.0} .. {:.0} rad/s", one.without.min_rotor_speed_rad_s, one.without.max_rotor_speed_rad_s),
    );
    row(r, "rotor clamps", "-", one.with.rotor_clamps.to_string(), one.without.rotor_clamps.to_string());
    let _ = writeln!(
        r,
        "\nRotor bounds of the spec: {:.0} .. {:.0} rad/s.\n",
        one.with.rotor_speed_bounds_rad_s[0], one.with.rotor_speed_bounds_rad_s[1]
    );
    if let Some(f32) = &one.single_precision {
        let _ = writeln!(
            r,
            "The same run (with H1) with the controller in single precision on the f32 kernels, as on a Cortex-M4F (`experiment1/metrics_f32.json`): max position error {:.4} m (f64: {:.4} m), max orientation error {:.2} deg, max tilt {:.2} deg, {} rotor clamps{}.\n",
            f32.max_position_error_m,
            one.with.max_position_error_m,
            deg(f32.max_orientation_error_rad),
            deg(f32.max_platform_tilt_rad),
            f32.rotor_clamps,
            stop(f32)
        );
    }
    let _ = writeln!(
        r,
        "![Fig. 4](experiment1/fig4.png)\n\n![Fig. 3](experiment1/fig3.png)\n\n![tilt](experiment1/tilt_with_and_without_h1.png)\n\nIn 3D: [experiment1/replay.html](experiment1/replay.html) (`skyarm replay`; one file, opens offline).\n"
    );
}

/// Experiment II's section: the obstacle, the table against the paper, figures.
fn experiment_two(r: &mut String, two: &Outcome) {
    let _ = writeln!(r, "## Experiment II: translation past an obstacle (tilthex_arm2)\n");
    if let Some((o, distance)) = &two.obstacle {
        let _ = writeln!(
            r,
            "The obstacle lies in the platform's way: a ball {:.2} m across centred at ({:.3}, {:.3}, {:.3}) m, placed from the nominal flight without H2 (ideal plant) so that the platform's nominal path passes {distance:.3} m from its centre, inside its radius. The controller of this experiment has no disturbance observer and `K_N = 8` (sim/src/experiments/paper.rs, `dodging_controller`); everything else is the default.\n",
            2.0 * o.radius,
            o.center[0],
            o.center[1],
            o.center[2]
        );
    }
    let _ = writeln!(r, "| | paper | skyarm with H2 | skyarm without H2 |\n|---|---|---|---|");
    row(
        r,
        "min clearance",
        "> 0 (Fig. 5)",
        format!("{:.4} m", two.with.min_clearance_m.unwrap_or(f64::NAN)),
        format!(
            "{:.4} m{}",
            two.without.min_clearance_m.unwrap_or(f64::NAN),
            if two.without.min_clearance_m.is_some_and(|c| c <= 0.0) { " (contact)" } else { "" }
        ),
    );
    row(
        r,
        "max pitch",
        "6 deg",
        format!("{:.2} deg", deg(two.with.max_platform_pitch_rad)),
        format!("{:.2} deg", deg(two.without.max_platform_pitch_rad)),
    );
    row(
        r,
        "max position error",
        "very small (Fig. 6b)",
        format!("{:.4} m", two.with.max_position_error_m),
        format!("{:.4} m", two.without.max_position_error_m),
    );
    row(
        r,
        "max orientation error",
        "very small (Fig. 6c)",
        format!("{:.2} deg", deg(two.with.max_orientation_error_rad)),
        format!("{:.2} deg", deg(two.without.max_orientation_error_rad)),
    );
    row(
        r,
        "rotor speeds",
        "positive, near hover (Fig. 6e)",
        format!("{:.0} .. {:.0} rad/s", two.with.min_rotor_speed_rad_s, two.with.max_rotor_speed_rad_s),
        format!("{:.0} .. {:.0} rad/s", two.without.min_rotor_speed_rad_s, two.without.max_rotor_speed_rad_s),
    );
    let _ = writeln!(
        r,
        "\n![Fig. 6](experiment2/fig6.png)\n\n![Fig. 5](experiment2/fig5.png)\n\n![clearance](experiment2/clearance_with_and_without_h2.png)\n\nIn 3D: [experiment2/replay.html](experiment2/replay.html).\n"
    );
}

/// One Monte Carlo study's section: its table per k, the comparison with Fig. 7, its figure
/// and the replay of its first unstable trial.
fn study(r: &mut String, part: &Part) {
    let Part { title, dir, command, summary: s, replay } = part;
    let _ = writeln!(r, "## Experiment III: Monte Carlo ({title})\n");
    let seeds = s.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        r,
        "Written by `{command}`. {} trials per condition and seed on {}, {}; seeds {seeds}; {:.0} s. Paper (Fig. 7): no unstable trial up to k = 10, some at k = 15; the error grows with k.\n",
        s.trials_per_condition, s.model, s.trajectory, s.seconds
    );
    let sampler = if s.physical_inertia {
        "Inertia factors that no body of the drawn mass could have (below a ball of osmium, the densest element; see docs/simulation.md) are drawn again; the last column counts the trials where that happened."
    } else {
        "Inertia factors are kept as drawn, also those no body could have (near zero, or negative at k = 15, which ends a trial as inertia_not_positive_definite); the last column counts the trials that drew one."
    };
    let _ = writeln!(r, "{sampler}\n");
    let _ = writeln!(
        r,
        "| k | unstable | per seed | why | RMS error median [m] | quartiles | max of max error [m] | unrealizable inertia drawn | plant cannot hover (of them unstable) |\n|---|---|---|---|---|---|---|---|---|"
    );
    for c in &s.conditions {
        let why: Vec<String> = c.reasons.iter().map(|(n, k)| format!("{n}: {k}")).collect();
        let q = &c.rms_position_error_m;
        let errors = if c.trials > c.unstable {
            format!("{:.4} | {:.4} .. {:.4} | {:.4}", q.median, q.q1, q.q3, c.max_position_error_m.max)
        } else {
            "- | - | - (no stable trial)".into()
        };
        let _ = writeln!(
            r,
            "| {} | {} / {} | {} .. {} | {} | {errors} | {} | {} ({}) |",
            c.k,
            c.unstable,
            c.trials,
            c.unstable_min,
            c.unstable_max,
            why.join(", "),
            c.trials_with_unrealizable_inertia,
            c.cannot_hover,
            c.cannot_hover_unstable
        );
    }
    let _ = writeln!(r, "\n{}", compare_with_fig7(s));
    let _ = writeln!(r, "\n![Fig. 7]({dir}/fig7.png)\n");
    if let Some(page) = replay {
        let _ = writeln!(r, "Its first unstable trial in 3D: [{page}]({page}).\n");
    }
}

/// The ablations' section (`skyarm run --full`).
fn ablations(r: &mut String, a: &Ablations) {
    let seeds = a.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        r,
        "## Ablations\n\nWritten by `skyarm ablate` (also part of `skyarm run --full`), on {} with seeds {seeds}: each addition to the paper removed in turn, the paper's controller as written (scenarios/paper_controller.yaml), and the paper's with the self-motion damping alone. `results/ablations/summary.json` has the numbers.\n",
        a.model
    );
    let _ = writeln!(r, "{}", super::ablate::table(a));
}

/// Unstable trials of study `dir` at the uncertainty factors `ks`, and of how many.
fn unstable(studies: &[Part], dir: &str, ks: impl Fn(f64) -> bool) -> Option<(usize, usize)> {
    let s = &studies.iter().find(|p| p.dir == dir)?.summary;
    let of = s.conditions.iter().filter(|c| ks(c.k));
    Some(of.fold((0, 0), |(u, n), c| (u + c.unstable, n + c.trials)))
}

fn count(x: Option<(usize, usize)>) -> String {
    x.map_or("-".into(), |(u, n)| format!("{u} / {n}"))
}

/// The robustness targets, each beside what the paper's controller and the previous default
/// do, and whether it holds (`skyarm run --full` only: the studies it needs).
fn targets(c: &Contents) -> Option<String> {
    let st = c.studies;
    st.iter().find(|p| p.dir == "montecarlo_full_uncertainty_previous")?;
    let mut r = String::from(
        "## Robustness targets\n\nEach target on evaluation seeds (5 seeds x 100 trials pooled for tilthex_arm4, 50 trials on seed 1001 for each study model), beside the paper's controller as written and the previous default (velocities used as measured, no state estimator, on the differentiated sensing where it differs from the default; the default and the paper's controller sense with the IMU suite). The studies are the sections below.\n\n| target | paper's controller | previous default | default | holds |\n|---|---|---|---|---|\n",
    );
    let mut row = |target: String, paper: String, previous: String, now: String, holds: bool| {
        let _ = writeln!(r, "| {target} | {paper} | {previous} | {now} | {} |", if holds { "yes" } else { "**no**" });
    };
    // `limit` of every 500 trials (the targets' pool), scaled to the trials flown.
    let at_most = |x: Option<(usize, usize)>, limit: usize| x.is_some_and(|(u, n)| u * 500 <= limit * n);
    let small = |k: f64| k <= 5.0;
    let ten = |k: f64| k == 10.0;
    let fifteen = |k: f64| k == 15.0;
    let full = |suffix: &str, ks: &dyn Fn(f64) -> bool| unstable(st, &format!("montecarlo_full_uncertainty{suffix}"), ks);
    row(
        "every realistic error, k <= 5: no unstable trial".into(),
        count(full("_paper", &small)),
        count(full("_previous", &small)),
        count(full("", &small)),
        at_most(full("", &small), 0),
    );
    row(
        "every realistic error, k = 10: at most 25 of 500".into(),
        count(full("_paper", &ten)),
        count(full("_previous", &ten)),
        count(full("", &ten)),
        at_most(full("", &ten), 25),
    );
    let default = unstable(st, "montecarlo", fifteen);
    let paper_default = unstable(st, "montecarlo_paper_controller", fifteen);
    row("default errors, k = 15: no unstable trial".into(), count(paper_default), count(default), count(default), at_most(default, 0));
    let reference = unstable(st, "montecarlo", ten).map(|(u, n)| u as f64 / n as f64);
    for p in st.iter().filter(|p| p.dir.starts_with("models/") && !p.dir.ends_with("_paper")) {
        let name = &p.summary.model;
        let paper_dir = format!("{}_paper", p.dir);
        let (now, paper) = (unstable(st, &p.dir, small), unstable(st, &paper_dir, small));
        row(format!("{name}, default errors, k <= 5: no unstable trial"), count(paper), count(now), count(now), at_most(now, 0));
        let (now, paper) = (unstable(st, &p.dir, ten), unstable(st, &paper_dir, ten));
        let holds = match (now, reference) {
            (Some((u, n)), Some(rate)) => u as f64 / n as f64 <= rate,
            _ => false,
        };
        let rate = reference.map_or(String::new(), |x| format!(" ({:.0} % on tilthex_arm4)", 100.0 * x));
        row(format!("{name}, default errors, k = 10: no more than tilthex_arm4{rate}"), count(paper), count(now), count(now), holds);
    }
    let main = c.one.with.max_position_error_m;
    row(
        format!("experiment I at k = 1 within 0.01 m (seed {})", c.one.with.seed),
        "-".into(),
        format!("{main:.4} m"),
        format!("{main:.4} m"),
        main <= 0.01,
    );
    let worst = c.seeds.iter().map(|s| s.one.max_position_error_m).fold(main, f64::max);
    row(
        format!("experiment I at k = 1 within 0.01 m (worst of {} seeds)", c.seeds.len().max(1)),
        "-".into(),
        format!("{worst:.4} m"),
        format!("{worst:.4} m"),
        worst <= 0.01,
    );
    r.push('\n');
    Some(r)
}

/// Experiments I and II on several scenario seeds: one row each, then the median and the worst.
fn seeds_table(r: &mut String, seeds: &[SeedOutcome]) {
    let _ = writeln!(
        r,
        "## Experiments I and II over {} scenario seeds\n\nThe runs above on each seed (parameter errors at k = 1 and every noise drawn again). Experiment II's contact depth without H2 is the negative clearance.\n",
        seeds.len()
    );
    let _ = writeln!(
        r,
        "| seed | I: max position error [m] | I: max tilt [deg] | II: min clearance with H2 [m] | II: max pitch [deg] | II: min clearance without H2 [m] | stops |\n|---|---|---|---|---|---|---|"
    );
    let rows: Vec<[f64; 5]> = seeds
        .iter()
        .map(|s| {
            [
                s.one.max_position_error_m,
                deg(s.one.max_platform_tilt_rad),
                s.two.min_clearance_m.unwrap_or(f64::NAN),
                deg(s.two.max_platform_pitch_rad),
                s.two_without.min_clearance_m.unwrap_or(f64::NAN),
            ]
        })
        .collect();
    for (s, v) in seeds.iter().zip(&rows) {
        let stops: Vec<String> = [&s.one, &s.two].iter().filter_map(|m| m.stop.clone()).collect();
        let _ = writeln!(r, "| {} | {:.4} | {:.2} | {:.4} | {:.2} | {:.4} | {} |", s.seed, v[0], v[1], v[2], v[3], v[4], stops.join("; "));
    }
    let column = |k: usize| -> Vec<f64> { rows.iter().map(|v| v[k]).collect() };
    let median = |k: usize| super::stats::quartiles(&column(k)).median;
    let max = |k: usize| column(k).into_iter().fold(f64::NEG_INFINITY, f64::max);
    let min = |k: usize| column(k).into_iter().fold(f64::INFINITY, f64::min);
    let _ = writeln!(r, "| median | {:.4} | {:.2} | {:.4} | {:.2} | {:.4} | |", median(0), median(1), median(2), median(3), median(4));
    let _ = writeln!(r, "| worst | {:.4} | {:.2} | {:.4} | {:.2} | {:.4} | |\n", max(0), max(1), min(2), max(3), min(4));
}

/// How a study compares with Fig. 7, in words computed from its numbers.
fn compare_with_fig7(s: &Summary) -> String {
    let up_to_10: usize = s.conditions.iter().filter(|c| c.k <= 10.0).map(|c| c.unstable).sum();
    let trials_up_to_10: usize = s.conditions.iter().filter(|c| c.k <= 10.0).map(|c| c.trials).sum();
    let medians: Vec<f64> = s.conditions.iter().filter(|c| c.trials > c.unstable).map(|c| c.rms_position_error_m.median).collect();
    let grows = medians.windows(2).all(|w| w[1] >= w[0]);
    let mut text = format!(
        "Against Fig. 7: {up_to_10} of {trials_up_to_10} trials with k <= 10 are unstable (paper: none); the median RMS error {} with k.",
        if grows { "grows" } else { "does not grow monotonically" }
    );
    // The lightest body drawn explains a failure only where the unstable trials drew
    // markedly lighter bodies than the stable ones; elsewhere it is said not to.
    let with_both = s.conditions.iter().filter(|c| c.unstable > 0 && c.trials > c.unstable);
    let (lighter, not): (Vec<&super::montecarlo::Condition>, Vec<_>) =
        with_both.partition(|c| c.smallest_inertia_factor_unstable.median < 0.5 * c.smallest_inertia_factor_stable.median);
    for c in lighter {
        let _ = write!(
            text,
            " At k = {}, the unstable trials drew lighter bodies: the smallest inertia factor has a median of {:.2} over them and {:.2} over the stable ones.",
            c.k, c.smallest_inertia_factor_unstable.median, c.smallest_inertia_factor_stable.median
        );
    }
    if !not.is_empty() {
        let ks: Vec<String> = not.iter().map(|c| c.k.to_string()).collect();
        let _ = write!(text, " At k = {}, the smallest inertia factor drawn does not separate unstable from stable trials.", ks.join(", "));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::super::montecarlo::{Condition, Summary};
    use super::super::stats::quartiles;
    use super::compare_with_fig7;

    fn condition(k: f64, unstable: usize, lightest_unstable: f64, lightest_stable: f64, median_error: f64) -> Condition {
        Condition {
            k,
            trials: 10,
            unstable,
            unstable_min: unstable,
            unstable_max: unstable,
            reasons: vec![],
            trials_with_unrealizable_inertia: 0,
            cannot_hover: 0,
            cannot_hover_unstable: 0,
            rms_position_error_m: quartiles(&[median_error]),
            max_position_error_m: quartiles(&[median_error]),
            smallest_inertia_factor_unstable: quartiles(&[lightest_unstable]),
            smallest_inertia_factor_stable: quartiles(&[lightest_stable]),
        }
    }

    /// The sentence is computed from the numbers: counts up to k = 10, whether the error
    /// grows, and the lightest body named only where it separates unstable from stable.
    #[test]
    fn the_comparison_with_fig7_says_what_the_numbers_say() {
        let summary = Summary {
            model: "m".into(),
            trajectory: "t".into(),
            seeds: vec![1],
            trials_per_condition: 10,
            physical_inertia: true,
            bounds: Default::default(),
            conditions: vec![condition(0.0, 0, 0.0, 1.0, 0.001), condition(10.0, 2, 0.05, 0.5, 0.04), condition(15.0, 3, 0.5, 0.45, 0.06)],
            seconds: 0.0,
        };
        let text = compare_with_fig7(&summary);
        assert!(text.starts_with("Against Fig. 7: 2 of 20 trials with k <= 10 are unstable"), "{text}");
        assert!(text.contains("error grows with k"), "{text}");
        assert!(
            text.contains("At k = 10, the unstable trials drew lighter bodies: the smallest inertia factor has a median of 0.05"),
            "{text}"
        );
        assert!(text.contains("At k = 15, the smallest inertia factor drawn does not separate"), "{text}");
        assert!(!text.contains("At k = 0"), "{text}");
    }
}
