//! Which seeds tune and which report. Every gain, bound and default of the controller and
//! the study was chosen looking at results on the tuning seeds; the report's studies fly the
//! evaluation seeds, never looked at while tuning. The rule: evaluation seeds are 1001,
//! 1002, ... in order (a study of five flies 1001-1005); tuning used the seeds below and only
//! those. A seed of a study is the root of every trial's own (`(seed, k, index)` hashed).

/// The seeds the defaults were tuned on (the first sessions' studies: 2018 and 7 for the
/// report, 1-5 for the spreads quoted while tuning).
pub const TUNING: [u64; 7] = [2018, 1, 2, 3, 4, 5, 7];

/// The first `count` evaluation seeds: 1001, 1002, ...
pub fn evaluation(count: usize) -> Vec<u64> {
    (1..=count as u64).map(|i| 1000 + i).collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn evaluation_seeds_are_not_tuning_seeds() {
        let seeds = super::evaluation(100);
        assert_eq!(&seeds[..2], &[1001, 1002]);
        assert!(seeds.iter().all(|s| !super::TUNING.contains(s)));
    }
}
