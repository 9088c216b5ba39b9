//! `skyarm gen` and `skyarm stats`: the generator's output and its operation counts.

use serde::Serialize;
use skyarm_codegen::stats::{OpCount, after, before};
use skyarm_codegen::{EmitOptions, Generated, generate};
use skyarm_spec::Model;

/// Operation counts of one quantity.
#[derive(Clone, Debug, Serialize)]
pub struct QuantityStats {
    pub quantity: String,
    pub before: OpCount,
    pub after: OpCount,
}

/// What `skyarm stats` reports.
#[derive(Debug, Serialize)]
pub struct Stats {
    pub model: String,
    pub generation_ms: f64,
    pub quantities: Vec<QuantityStats>,
}

pub fn stats(model: &Model) -> (Stats, Generated) {
    let generated = generate(model, EmitOptions::default());
    let d = &generated.derivation;
    let mut quantities: Vec<QuantityStats> = d
        .quantities
        .iter()
        .map(|q| QuantityStats { quantity: q.name.to_string(), before: before(&d.graph, &q.entries), after: after(&d.graph, &q.entries) })
        .collect();
    let all: Vec<_> = d.quantities.iter().flat_map(|q| q.entries.iter().copied()).collect();
    quantities.push(QuantityStats { quantity: "all (evaluate)".into(), before: before(&d.graph, &all), after: after(&d.graph, &all) });
    (Stats { model: model.name.clone(), generation_ms: generated.seconds * 1e3, quantities }, generated)
}

/// The table `skyarm stats` prints.
pub fn render(stats: &Stats) -> String {
    let mut out = format!("model {}: generated in {:.1} ms\n", stats.model, stats.generation_ms);
    out += &format!(
        "{:<16} {:>12} {:>12} {:>6} {:>6} | {:>9} {:>9} {:>6} {:>6} {:>5}\n",
        "quantity", "add before", "mul before", "div", "trig", "add after", "mul after", "neg", "div", "trig"
    );
    for q in &stats.quantities {
        out += &format!(
            "{:<16} {:>12.0} {:>12.0} {:>6.0} {:>6.0} | {:>9.0} {:>9.0} {:>6.0} {:>6.0} {:>5.0}\n",
            q.quantity,
            q.before.add,
            q.before.mul,
            q.before.div,
            q.before.trig,
            q.after.add,
            q.after.mul,
            q.after.neg,
            q.after.div,
            q.after.trig
        );
    }
    out
}
