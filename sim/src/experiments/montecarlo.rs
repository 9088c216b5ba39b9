//! Experiment III (Sec. 5.2, Fig. 7): robustness to model errors. For each uncertainty factor
//! `k` the parameter errors of Sec. 4.1 are scaled by `k` (truncated at two standard
//! deviations; inertias no body of the drawn mass could have are drawn again, see
//! `sim::perturb`) with every other effect on, and `trials` plants are drawn and flown along a
//! figure eight. A trial is unstable when its state goes non-finite, its inertia matrix stops
//! being positive definite (a negative inertia kept as drawn), the end-effector error exceeds
//! 0.5 m, the platform tilts past 60 deg, or a rotor stays clamped for 1 s; the first bound
//! to fire is recorded. Trials run in parallel; each draws from its own seeded stream, so the
//! numbers do not depend on the thread count.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use super::plot;
use super::record::RunRecord;
use super::setup::{Plantable, RunOptions, bent_arm, model, run, start_state};
use super::stats::{Quartiles, quartiles};
use crate::trajectory::Trajectory;
use crate::{Bounds, Draw, Scenario};

/// What to run.
#[derive(Clone, Debug)]
pub struct Study {
    pub model: String,
    pub trials: usize,
    pub conditions: Vec<f64>,
    /// Study seeds: each flies `trials` per condition; the summary pools them and gives the
    /// spread of the unstable count across them.
    pub seeds: Vec<u64>,
    pub threads: usize,
    /// Every trial starts from this scenario (its seed and k are set per trial).
    pub scenario: Scenario,
    pub bounds: Bounds,
}

impl Default for Study {
    fn default() -> Self {
        Study {
            model: "tilthex_arm4".into(),
            trials: 100,
            conditions: vec![0.0, 1.0, 2.0, 3.0, 5.0, 10.0, 15.0],
            seeds: super::seeds::evaluation(1),
            threads: 0,
            scenario: Scenario::default(),
            bounds: Bounds::default(),
        }
    }
}

/// One trial's outcome.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Trial {
    pub k: f64,
    pub index: usize,
    /// The study seed it belongs to, and its own (from that, `k` and `index`).
    pub study_seed: u64,
    pub seed: u64,
    pub stable: bool,
    pub reason: String,
    pub stop_time: Option<f64>,
    pub rms_position_error: f64,
    pub max_position_error: f64,
    pub max_tilt: f64,
    /// Rotor clamps over the run (the allocation's and the rotor lead's), summed over steps.
    pub rotor_clamps: usize,
    pub factors: Vec<(String, f64)>,
    /// Absolute errors drawn (rad or m), see `sim::perturb`.
    pub offsets: Vec<(String, f64)>,
    /// Inertia draws no body of the drawn mass could have (see `sim::perturb`).
    pub unrealizable_inertias: usize,
    /// The plant's hover inputs past the rotor bounds at the start (`sim::hover`; nonzero:
    /// no controller can fly this plant).
    pub hover_clamped: usize,
    /// Each rotor's time constant as the law identified it by the end, over the scenario's
    /// nominal `rotor_time_constant` (empty without the identification): the scale of the
    /// drawn `rotor_lag.rotorK` beside it, so the two columns say how well it found them.
    pub identified_lags: Vec<f64>,
    /// `Run::hover_margin`.
    pub hover_margin: f64,
}

/// Per-condition statistics (`summary.json`).
#[derive(Clone, Debug, Serialize)]
pub struct Condition {
    pub k: f64,
    pub trials: usize,
    pub unstable: usize,
    /// The fewest and most unstable trials of one study seed.
    pub unstable_min: usize,
    pub unstable_max: usize,
    /// How many trials each instability criterion ended.
    pub reasons: Vec<(String, usize)>,
    /// Trials that drew an inertia no body of its mass could have (drawn again unless the
    /// study keeps such draws).
    pub trials_with_unrealizable_inertia: usize,
    /// Trials whose plant cannot hover within its rotor bounds (`Trial::hover_clamped`), and
    /// how many of them were unstable: the rest of `unstable` is the controller's.
    pub cannot_hover: usize,
    pub cannot_hover_unstable: usize,
    /// Over the stable trials.
    pub rms_position_error_m: Quartiles,
    pub max_position_error_m: Quartiles,
    /// Per trial, the smallest inertia factor any body drew (a body much lighter in rotation
    /// than the model is over-driven by the inner loop), over the unstable and the stable trials.
    pub smallest_inertia_factor_unstable: Quartiles,
    pub smallest_inertia_factor_stable: Quartiles,
}

#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub model: String,
    pub trajectory: String,
    pub seeds: Vec<u64>,
    /// Per seed.
    pub trials_per_condition: usize,
    /// Unrealizable inertia draws are drawn again (`errors.physical`).
    pub physical_inertia: bool,
    pub bounds: Bounds,
    pub conditions: Vec<Condition>,
    /// Wall-clock time, printed but not written: `summary.json` holds results only, so that
    /// a study run whole and one merged from shards compare byte for byte.
    #[serde(skip)]
    pub seconds: f64,
}

/// The trial seed: a hash of the study seed, the uncertainty factor and the trial index, so
/// that `--k 10` flies the same plants as the default list's k = 10.
fn trial_seed(seed: u64, k: f64, index: usize) -> u64 {
    skyarm_spec::fnv1a(&format!("{seed}/{k}/{index}"))
}

/// The seed and run options of trial `index` at uncertainty `k`: the study and a replay of
/// one of its trials fly the same plant.
fn trial_options(study: &Study, study_seed: u64, k: f64, index: usize) -> (u64, RunOptions) {
    let seed = trial_seed(study_seed, k, index);
    let scenario = Scenario { seed, uncertainty_k: k, ..study.scenario.clone() };
    (seed, RunOptions { bounds: study.bounds, ..RunOptions::new(scenario) })
}

/// The study's start state and figure eight for its model; after a take-off from a stand
/// (`Scenario::release`) the eight starts that much later.
fn course(plantable: &Plantable, scenario: &Scenario) -> (Vec<f64>, Trajectory) {
    let q0 = start_state(&plantable.model, 1.5, &bent_arm(&plantable.model));
    let (position, rotation) = plantable.end_effector(&q0);
    let mut trajectory = eight(position, rotation);
    if let Trajectory::Eight { start, .. } = &mut trajectory {
        *start += scenario.release;
    }
    (q0, trajectory)
}

/// Flies trial `index` of every condition (of the first seed) again with every control step
/// recorded, and writes its time series and `run.json` into `dir/replay_k{k}_trial{index}/`
/// (the experiments' columns; `skyarm replay` reads the directory). Returns, per condition,
/// the directory and the run's summary.
pub fn replay(study: &Study, index: usize, dir: &Path) -> Result<Vec<(std::path::PathBuf, crate::Summary, Draw)>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let plantable = model(&study.model)?;
    let (q0, trajectory) = course(&plantable, &study.scenario);
    let mut out = Vec::new();
    for &k in &study.conditions {
        let (_, options) = trial_options(study, study.seeds[0], k, index);
        let scenario = options.scenario.clone();
        let r = run(&plantable, &q0, trajectory.clone(), RunOptions { record_every: 1, ..options });
        let path = dir.join(format!("replay_k{k}_trial{index}"));
        let label = format!("Monte Carlo trial {index} at k = {k} (study seed {})", study.seeds[0]);
        RunRecord::of(label, &r, &scenario, &plantable.model, &[]).write_with(&path, &r, plantable.model.nq())?;
        out.push((path, r.summary, r.draw));
    }
    Ok(out)
}

/// The figure eight of experiment III: 1.2 m by 0.4 m in the horizontal plane, 16 s.
pub fn eight(position: [f64; 3], rotation: [[f64; 3]; 3]) -> Trajectory {
    Trajectory::Eight { position, rotation, a: 0.6, b: 0.4, loops: 1.0, start: 1.0, duration: 16.0 }
}

/// How a study tells of its trials as they end.
#[derive(Clone, Copy)]
pub enum Progress<'a> {
    Silent,
    /// A bar on the terminal (stderr).
    Bar,
    /// `(done, total)` after each trial, from the worker that flew it (Python's display).
    Each(&'a (dyn Fn(usize, usize) + Sync)),
}

impl From<bool> for Progress<'_> {
    /// A bar where `bar` is set, nothing otherwise.
    fn from(bar: bool) -> Self {
        if bar { Progress::Bar } else { Progress::Silent }
    }
}

/// Runs the study and writes `summary.json`, `trials.csv` and `fig7.png` into `dir`.
pub fn run_study<'a>(study: &Study, dir: &Path, progress: impl Into<Progress<'a>>) -> Result<Summary, String> {
    run_study_with_trials(study, dir, progress).map(|(summary, _)| summary)
}

/// [`run_study`], the trials kept.
pub fn run_study_with_trials<'a>(study: &Study, dir: &Path, progress: impl Into<Progress<'a>>) -> Result<(Summary, Vec<Trial>), String> {
    let start = std::time::Instant::now();
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let trials = fly_trials(study, |_| true, progress)?;
    let mut summary = summarize(study, &trials);
    summary.seconds = start.elapsed().as_secs_f64();
    write_results(dir, &summary, &trials)?;
    Ok((summary, trials))
}

/// The trials of the study (in the order of its seeds, then conditions, then index) whose
/// position in that order `owns` (every one, or one shard's: `Shard::owns`).
pub(crate) fn fly_trials<'a>(study: &Study, owns: impl Fn(usize) -> bool, progress: impl Into<Progress<'a>>) -> Result<Vec<Trial>, String> {
    let progress = progress.into();
    let plantable = model(&study.model)?;
    let (q0, trajectory) = course(&plantable, &study.scenario);
    let (conditions, trials) = (study.conditions.len(), study.trials);
    let jobs: Vec<(u64, usize, usize)> = study
        .seeds
        .iter()
        .flat_map(|&seed| (0..conditions).flat_map(move |c| (0..trials).map(move |i| (seed, c, i))))
        .enumerate()
        .filter(|(position, _)| owns(*position))
        .map(|(_, job)| job)
        .collect();
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    let bar = matches!(progress, Progress::Bar).then(|| {
        let bar = indicatif::ProgressBar::new(jobs.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {per_sec}, {eta} left")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let pool = rayon::ThreadPoolBuilder::new().num_threads(study.threads).build().map_err(|e| e.to_string())?;
    let trials: Vec<Trial> = pool.install(|| {
        jobs.par_iter()
            .map(|&(study_seed, c, i)| {
                let k = study.conditions[c];
                let (seed, options) = trial_options(study, study_seed, k, i);
                let r = run(&plantable, &q0, trajectory.clone(), options);
                let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(bar) = &bar {
                    bar.inc(1);
                }
                if let Progress::Each(tell) = progress {
                    tell(finished, total);
                }
                let s = &r.summary;
                Trial {
                    k,
                    index: i,
                    study_seed,
                    seed,
                    stable: s.stop.is_none(),
                    reason: s.stop.as_ref().map_or("stable".into(), |(_, why)| why.label().into()),
                    stop_time: s.stop.as_ref().map(|(t, _)| *t),
                    rms_position_error: s.rms_position_error,
                    max_position_error: s.max_position_error,
                    max_tilt: s.max_tilt,
                    rotor_clamps: s.rotor_clamps,
                    factors: r.draw.factors,
                    offsets: r.draw.offsets,
                    unrealizable_inertias: r.draw.unrealizable_inertias,
                    hover_clamped: r.hover_clamped,
                    hover_margin: r.hover_margin,
                    identified_lags: r.identified_time_constants.iter().flatten().map(|t| t / study.scenario.rotor_time_constant).collect(),
                }
            })
            .collect()
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    Ok(trials)
}

/// The per-condition statistics of `trials` (no wall-clock time: the caller sets it).
pub(crate) fn summarize(study: &Study, trials: &[Trial]) -> Summary {
    let conditions: Vec<Condition> = study
        .conditions
        .iter()
        .map(|&k| {
            let of_k: Vec<&Trial> = trials.iter().filter(|t| t.k == k).collect();
            let stable: Vec<&&Trial> = of_k.iter().filter(|t| t.stable).collect();
            let mut reasons: Vec<(String, usize)> = Vec::new();
            for t in of_k.iter().filter(|t| !t.stable) {
                match reasons.iter_mut().find(|(r, _)| *r == t.reason) {
                    Some(entry) => entry.1 += 1,
                    None => reasons.push((t.reason.clone(), 1)),
                }
            }
            let unstable_of = |seed: u64| of_k.iter().filter(|t| t.study_seed == seed && !t.stable).count();
            let per_seed: Vec<usize> = study.seeds.iter().map(|&seed| unstable_of(seed)).collect();
            let smallest_inertia = |t: &Trial| crate::perturb::lightest_inertia(&t.factors).map_or(f64::INFINITY, |(_, f)| f);
            Condition {
                k,
                trials: of_k.len(),
                unstable: of_k.len() - stable.len(),
                unstable_min: per_seed.iter().copied().min().unwrap_or(0),
                unstable_max: per_seed.iter().copied().max().unwrap_or(0),
                reasons,
                trials_with_unrealizable_inertia: of_k.iter().filter(|t| t.unrealizable_inertias > 0).count(),
                cannot_hover: of_k.iter().filter(|t| t.hover_clamped > 0).count(),
                cannot_hover_unstable: of_k.iter().filter(|t| t.hover_clamped > 0 && !t.stable).count(),
                rms_position_error_m: quartiles(&stable.iter().map(|t| t.rms_position_error).collect::<Vec<_>>()),
                max_position_error_m: quartiles(&stable.iter().map(|t| t.max_position_error).collect::<Vec<_>>()),
                smallest_inertia_factor_unstable: quartiles(
                    &of_k.iter().filter(|t| !t.stable).map(|t| smallest_inertia(t)).collect::<Vec<_>>(),
                ),
                smallest_inertia_factor_stable: quartiles(&stable.iter().map(|t| smallest_inertia(t)).collect::<Vec<_>>()),
            }
        })
        .collect();
    Summary {
        model: study.model.clone(),
        trajectory: "figure eight, 1.2 m x 0.4 m, 16 s".into(),
        seeds: study.seeds.clone(),
        trials_per_condition: study.trials,
        physical_inertia: study.scenario.errors.physical,
        bounds: study.bounds,
        conditions,
        seconds: 0.0,
    }
}

/// `summary.json`, `trials.csv` and `fig7.png` in `dir`.
pub(crate) fn write_results(dir: &Path, summary: &Summary, trials: &[Trial]) -> Result<(), String> {
    let text = serde_json::to_string_pretty(summary).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("summary.json"), text + "\n").map_err(|e| e.to_string())?;
    write_trials(&dir.join("trials.csv"), trials)?;
    let figure: Vec<(f64, usize, usize, Vec<f64>)> = summary
        .conditions
        .iter()
        .map(|c| (c.k, c.trials, c.unstable, trials.iter().filter(|t| t.k == c.k && t.stable).map(|t| t.rms_position_error).collect()))
        .collect();
    plot::monte_carlo(&dir.join("fig7.png"), &figure, "RMS position error [m]")
}

pub(crate) fn write_trials(path: &Path, trials: &[Trial]) -> Result<(), String> {
    let names: Vec<String> = trials.first().map(|t| t.factors.iter().map(|(n, _)| n.clone()).collect()).unwrap_or_default();
    let offsets: Vec<String> = trials.first().map(|t| t.offsets.iter().map(|(n, _)| n.clone()).collect()).unwrap_or_default();
    let mut out = String::from(
        "k,study_seed,trial,seed,stable,reason,stop_time_s,rms_position_error_m,max_position_error_m,max_tilt_rad,rotor_clamps,unrealizable_inertias,hover_clamped,hover_margin",
    );
    for n in names.iter().chain(&offsets) {
        let _ = write!(out, ",{n}");
    }
    let identified = trials.first().map_or(0, |t| t.identified_lags.len());
    for k in 1..=identified {
        let _ = write!(out, ",identified_lag.rotor{k}");
    }
    out.push('\n');
    for t in trials {
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{:.6e},{:.6e},{:.6e},{},{},{},{:.4}",
            t.k,
            t.study_seed,
            t.index,
            t.seed,
            t.stable,
            t.reason,
            t.stop_time.map_or(String::new(), |s| format!("{s:.3}")),
            t.rms_position_error,
            t.max_position_error,
            t.max_tilt,
            t.rotor_clamps,
            t.unrealizable_inertias,
            t.hover_clamped,
            t.hover_margin
        );
        for n in &names {
            let f = t.factors.iter().find(|(m, _)| m == n).map_or(1.0, |(_, f)| *f);
            let _ = write!(out, ",{f:.6}");
        }
        for n in &offsets {
            let x = t.offsets.iter().find(|(m, _)| m == n).map_or(0.0, |(_, x)| *x);
            let _ = write!(out, ",{x:.6e}");
        }
        for f in t.identified_lags.iter().chain(std::iter::repeat(&f64::NAN)).take(identified) {
            let _ = write!(out, ",{f:.6}");
        }
        out.push('\n');
    }
    std::fs::write(path, out).map_err(|e| format!("{}: {e}", path.display()))
}
