//! The paper's experiments (Sec. 5): I and II (paper.rs) and the Monte Carlo study III
//! (montecarlo.rs), with their figures (plot.rs) and the report (report.rs).

pub mod ablate;
pub mod montecarlo;
pub mod paper;
pub mod plot;
pub mod record;
pub mod report;
pub mod seeds;
pub mod setup;
pub mod shard;
pub mod stats;
