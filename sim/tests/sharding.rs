//! A study sharded across machines and merged is the study run whole, byte for byte; a set
//! of shards that is not one whole study is refused with the reason.

use std::path::{Path, PathBuf};

use skyarm_sim::experiments::montecarlo::{Study, run_study};
use skyarm_sim::experiments::shard::{Shard, merge, run_shard};

fn study(seed: u64) -> Study {
    Study { trials: 3, conditions: vec![1.0, 5.0], seeds: vec![seed, seed + 1], threads: 2, ..Study::default() }
}

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

#[test]
fn three_shards_merge_into_the_unsharded_study() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let root = std::env::temp_dir().join(format!("skyarm-shards-{}", std::process::id()));
    let whole = root.join("whole");
    run_study(&study(7), &whole, false).unwrap();
    let shards: Vec<PathBuf> = (1..=3)
        .map(|index| {
            let dir = root.join(format!("shard{index}"));
            let flown = run_shard(&study(7), Shard { index, count: 3 }, &dir, false).unwrap();
            assert_eq!(flown, 4, "12 trials (two seeds) over 3 shards");
            dir
        })
        .collect();
    let merged = root.join("merged");
    merge(&shards, &merged).unwrap();
    for file in ["summary.json", "trials.csv", "fig7.png"] {
        assert!(read(&whole, file) == read(&merged, file), "{file} differs between the whole and the merged study");
    }
    let summary = String::from_utf8(read(&merged, "summary.json")).unwrap();
    assert!(!summary.contains("seconds"), "summary.json holds no wall-clock time");

    let missing = merge(&shards[..2], &root.join("missing")).unwrap_err();
    assert!(missing.contains("4 trials missing") && missing.contains("shard 3/3"), "{missing}");
    let twice = [shards[0].clone(), shards[1].clone(), shards[2].clone(), shards[0].clone()];
    let duplicated = merge(&twice, &root.join("twice")).unwrap_err();
    assert!(duplicated.contains("appears twice"), "{duplicated}");
    let other = root.join("other");
    run_shard(&study(8), Shard { index: 3, count: 3 }, &other, false).unwrap();
    let mismatched = merge(&[shards[0].clone(), shards[1].clone(), other.clone()], &root.join("mismatched")).unwrap_err();
    assert!(mismatched.contains("another study") && mismatched.contains(&other.display().to_string()), "{mismatched}");
    let _ = std::fs::remove_dir_all(root);
}
