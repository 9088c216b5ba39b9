//! A Monte Carlo study across machines: shard `I` of `N` flies the trials whose position in
//! the study's job list (conditions in order, then trial index) is `I - 1` modulo `N` (round
//! robin, so every shard gets every `k` alike), and writes them with the configuration and
//! its hash; [`merge`] checks that every trial of one configuration is there exactly once
//! and writes the same `summary.json`, `trials.csv` and `fig7.png` as an unsharded run.
//! Trials are seeded by (seed, k, index) alone, so a trial is the same plant on any shard.
//!
//! Files of a shard, in `DIR/montecarlo/`: `config.json` (the configuration, its hash and the
//! shard), `trials.json` (the trials at full precision: the merged statistics must equal
//! the unsharded ones bit for bit) and `trials.csv` (the shard's rows, for reading).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::montecarlo::{Study, Summary, Trial, fly_trials, summarize, write_results, write_trials};
use crate::{Bounds, Scenario};

/// Shard `index` (1-based) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// `"I/N"` with `1 <= I <= N`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {text:?}: expected I/N with 1 <= I <= N, e.g. 2/8");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether the job at `position` of the study's list (seeds, then conditions, then trial
    /// index) is this shard's.
    pub fn owns(&self, position: usize) -> bool {
        position % self.count == self.index - 1
    }
}

/// Everything that determines a study's trials, as written to `config.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Configuration {
    pub model: String,
    /// FNV-1a 64 of the model's spec (compiled in).
    pub spec_hash: String,
    pub skyarm_version: String,
    pub trials: usize,
    pub conditions: Vec<f64>,
    pub seeds: Vec<u64>,
    pub scenario: Scenario,
    pub bounds: Bounds,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct ConfigFile {
    /// FNV-1a 64 of the configuration's JSON: shards of one study share it.
    hash: String,
    shard: Shard,
    configuration: Configuration,
}

impl Configuration {
    pub fn of(study: &Study) -> Result<Configuration, String> {
        let info = crate::registry::find(&study.model)?.info();
        Ok(Configuration {
            model: study.model.clone(),
            spec_hash: format!("{:016x}", info.spec_hash),
            skyarm_version: env!("CARGO_PKG_VERSION").into(),
            trials: study.trials,
            conditions: study.conditions.clone(),
            seeds: study.seeds.clone(),
            scenario: study.scenario.clone(),
            bounds: study.bounds,
        })
    }

    fn hash(&self) -> Result<String, String> {
        let text = serde_json::to_string(self).map_err(|e| e.to_string())?;
        Ok(format!("{:016x}", skyarm_spec::fnv1a(&text)))
    }

    fn study(&self) -> Study {
        Study {
            model: self.model.clone(),
            trials: self.trials,
            conditions: self.conditions.clone(),
            seeds: self.seeds.clone(),
            threads: 0,
            scenario: self.scenario.clone(),
            bounds: self.bounds,
        }
    }
}

fn write(path: &Path, text: String) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// Flies shard `shard` of `study` into `dir` (`config.json`, `trials.json`, `trials.csv`);
/// returns how many trials it flew.
pub fn run_shard(study: &Study, shard: Shard, dir: &Path, progress: bool) -> Result<usize, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let configuration = Configuration::of(study)?;
    let trials = fly_trials(study, |position| shard.owns(position), progress)?;
    let config = ConfigFile { hash: configuration.hash()?, shard, configuration };
    write(&dir.join("config.json"), serde_json::to_string_pretty(&config).map_err(|e| e.to_string())? + "\n")?;
    write(&dir.join("trials.json"), serde_json::to_string(&trials).map_err(|e| e.to_string())? + "\n")?;
    write_trials(&dir.join("trials.csv"), &trials)?;
    Ok(trials.len())
}

fn read(dir: &Path) -> Result<(ConfigFile, Vec<Trial>), String> {
    let at = |name: &str| dir.join(name);
    let text = |p: PathBuf| std::fs::read_to_string(&p).map_err(|e| format!("{}: not a shard of a study ({e})", p.display()));
    let config: ConfigFile =
        serde_json::from_str(&text(at("config.json"))?).map_err(|e| format!("{}: {e}", at("config.json").display()))?;
    let trials: Vec<Trial> =
        serde_json::from_str(&text(at("trials.json"))?).map_err(|e| format!("{}: {e}", at("trials.json").display()))?;
    Ok((config, trials))
}

/// Merges the shards in `dirs` (each a `.../montecarlo` directory) into `out`, refusing a
/// set that is not one whole study: a shard of another configuration, a trial missing or
/// flown twice.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Summary, String> {
    let first = dirs.first().ok_or("merge: give at least one shard directory")?;
    let (reference, _) = read(first)?;
    if reference.configuration.hash()? != reference.hash {
        return Err(format!("{}: config.json's hash does not match its configuration (edited by hand?)", first.display()));
    }
    let mut by_trial: BTreeMap<(usize, usize, usize), (Trial, PathBuf)> = BTreeMap::new();
    let conditions = &reference.configuration.conditions;
    let seeds = &reference.configuration.seeds;
    for dir in dirs {
        let (config, trials) = read(dir)?;
        if config.hash != reference.hash {
            return Err(format!(
                "{}: a shard of another study (configuration {} against {} of {}): model, spec, scenario, k list, trials, seeds or version differ",
                dir.display(),
                config.hash,
                reference.hash,
                first.display()
            ));
        }
        for t in trials {
            let condition = conditions
                .iter()
                .position(|&k| k == t.k)
                .ok_or_else(|| format!("{}: trial {} has k = {}, not in the study's list", dir.display(), t.index, t.k))?;
            let seed = seeds
                .iter()
                .position(|&s| s == t.study_seed)
                .ok_or_else(|| format!("{}: trial {} has seed {}, not in the study's list", dir.display(), t.index, t.study_seed))?;
            if let Some((_, other)) = by_trial.get(&(seed, condition, t.index)) {
                return Err(format!(
                    "trial {} of k = {}, seed {} appears twice: in {} and in {} (a shard given twice?)",
                    t.index,
                    t.k,
                    t.study_seed,
                    other.display(),
                    dir.display()
                ));
            }
            by_trial.insert((seed, condition, t.index), (t, dir.clone()));
        }
    }
    let configuration = &reference.configuration;
    let count = reference.shard.count;
    let trials_per = configuration.trials;
    let missing: Vec<String> = (0..seeds.len())
        .flat_map(|s| (0..conditions.len()).flat_map(move |c| (0..trials_per).map(move |i| (s, c, i))))
        .enumerate()
        .filter(|(_, key)| !by_trial.contains_key(key))
        .map(|(position, (s, c, i))| {
            let owner = position % count + 1;
            format!("seed {} k = {} trial {i} (shard {owner}/{count})", seeds[s], conditions[c])
        })
        .collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(5).map(String::as_str).collect();
        return Err(format!("{} trials missing: {}{}", missing.len(), shown.join(", "), if missing.len() > 5 { ", ..." } else { "" }));
    }
    let trials: Vec<Trial> = by_trial.into_values().map(|(t, _)| t).collect();
    let study = configuration.study();
    let summary = summarize(&study, &trials);
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    write_results(out, &summary, &trials)?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_trial_has_exactly_one_shard() {
        for count in 1..6 {
            for position in 0..40 {
                let owners = (1..=count).filter(|&index| Shard { index, count }.owns(position)).count();
                assert_eq!(owners, 1, "{count} shards, job {position}");
            }
        }
    }

    #[test]
    fn shard_arguments_are_checked() {
        assert_eq!(Shard::parse("2/8"), Ok(Shard { index: 2, count: 8 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad:?}");
        }
    }
}
