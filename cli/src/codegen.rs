//! `skyarm gen` and `skyarm stats`: the generator's output and its operation counts.

use serde::Serialize;
use skyarm_codegen::stats::{FusedCount, OpCount, after, before, fused};
use skyarm_codegen::{EmitOptions, Generated, generate};
use skyarm_spec::Model;

/// Operation counts of one quantity.
#[derive(Clone, Debug, Serialize)]
pub struct QuantityStats {
    pub quantity: String,
    pub before: OpCount,
    pub after: OpCount,
    /// The fused kernel's (README, "Fused kernels"); none for the derivative kernels, which
    /// have no fused variant.
    pub fused: Option<FusedCount>,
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
    // Each quantity as its own kernel computes it, c + g (a kernel outside evaluate) too.
    let mut quantities: Vec<QuantityStats> =
        d.quantities.iter().chain([&d.fused_nonlinear_effects]).map(|q| kernel_stats(&d.graph, q.name, &q.entries)).collect();
    let all: Vec<_> = d.quantities.iter().flat_map(|q| q.entries.iter().copied()).collect();
    quantities.push(kernel_stats(&d.graph, "all (evaluate)", &all));
    if let Some(derivatives) = &d.derivatives {
        let count = |name: &str, entries: &[skyarm_codegen::expr::Id]| QuantityStats {
            quantity: name.to_string(),
            before: before(&d.graph, entries),
            after: after(&d.graph, entries),
            fused: None,
        };
        let rnea: Vec<_> = derivatives.dtau_dq.entries.iter().chain(&derivatives.dtau_dqd.entries).copied().collect();
        let rnea = count("rnea_derivatives", &rnea);
        let dgw = count("allocation_derivative", &derivatives.allocation.entries);
        // The forward dynamics' kernel calls M, c + g, G_w, dG_w/d eta and rnea_derivatives
        // (each its own kernel, so their counts add) and solves with M.
        let kernels =
            [d.quantity(skyarm_model::Quantity::MassMatrix), &d.fused_nonlinear_effects, d.quantity(skyarm_model::Quantity::Allocation)]
                .map(|q| count(q.name, &q.entries));
        let solve = skyarm_codegen::stats::forward_dynamics_solve(d.nq, d.nu);
        let sum = |f: fn(&QuantityStats) -> OpCount| kernels.iter().chain([&rnea, &dgw]).map(f).fold(solve, |a, b| a + b);
        let forward = QuantityStats {
            quantity: "forward_dynamics_derivatives".into(),
            before: sum(|q| q.before),
            after: sum(|q| q.after),
            fused: None,
        };
        // linearize copies the forward dynamics' partials into A and B: no arithmetic more.
        let linearize = QuantityStats { quantity: "linearize".into(), ..forward.clone() };
        quantities.extend([rnea, dgw, forward, linearize]);
    }
    (Stats { model: model.name.clone(), generation_ms: generated.seconds * 1e3, quantities }, generated)
}

/// A kernel of the table: its counts as derived, as emitted, and as emitted fused.
fn kernel_stats(graph: &skyarm_codegen::expr::Graph, name: &str, entries: &[skyarm_codegen::expr::Id]) -> QuantityStats {
    QuantityStats {
        quantity: name.to_string(),
        before: before(graph, entries),
        after: after(graph, entries),
        fused: Some(fused(graph, entries)),
    }
}

/// The table `skyarm stats` prints.
pub fn render(stats: &Stats) -> String {
    let mut out = format!("model {}: generated in {:.1} ms\n", stats.model, stats.generation_ms);
    out += &format!(
        "{:<16} {:>12} {:>12} {:>6} {:>6} | {:>9} {:>9} {:>6} {:>6} {:>5} | {:>6} {:>6} {:>6}\n",
        "quantity", "add before", "mul before", "div", "trig", "add after", "mul after", "neg", "div", "trig", "fma", "add", "mul"
    );
    for q in &stats.quantities {
        out += &format!(
            "{:<16} {:>12.0} {:>12.0} {:>6.0} {:>6.0} | {:>9.0} {:>9.0} {:>6.0} {:>6.0} {:>5.0} | {:>6} {:>6} {:>6}\n",
            q.quantity,
            q.before.add,
            q.before.mul,
            q.before.div,
            q.before.trig,
            q.after.add,
            q.after.mul,
            q.after.neg,
            q.after.div,
            q.after.trig,
            fused_column(q, |f| f.fma),
            fused_column(q, |f| f.add),
            fused_column(q, |f| f.mul)
        );
    }
    out
}

/// One column of the fused counts, `-` where the kernel has no fused variant.
fn fused_column(q: &QuantityStats, field: fn(&FusedCount) -> f64) -> String {
    q.fused.as_ref().map_or("-".into(), |f| format!("{:.0}", field(f)))
}

/// Where this binary's workspace was when it was built: the default path of the
/// `skyarm-model` and `skyarm-controller` crates a generated crate depends on.
pub fn default_skyarm_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(|p| p.to_path_buf()).unwrap_or_default()
}

/// `skyarm gen SPEC --crate DIR`: a standalone `no_std` crate named after the model, holding
/// its kernels and its `Model` (implementing `skyarm_model::Robot`), that a firmware adds as a
/// path dependency. It re-exports `skyarm_controller`, so that one dependency brings the
/// controller at the same version. Files are rewritten only when their text changes (cargo
/// then rebuilds only what changed).
pub fn write_crate(model: &Model, dir: &std::path::Path, skyarm: &std::path::Path) -> Result<(), String> {
    let generated = generate(model, EmitOptions::default());
    let path = |p: &std::path::Path| p.display().to_string().replace('\\', "/");
    let manifest = format!(
        "# @generated by `skyarm gen --crate` from {source} (spec hash {hash:016x}).\n\
         # Do not edit: change the spec and generate again.\n\
         [package]\n\
         name = \"{name}\"\n\
         version = \"0.1.0\"\n\
         edition = \"2024\"\n\
         description = \"skyarm kernels and model of {name}\"\n\
         publish = false\n\n\
         [dependencies]\n\
         libm = \"0.2\"\n\
         skyarm-model = {{ path = \"{model_crate}\", default-features = false }}\n\
         skyarm-controller = {{ path = \"{controller_crate}\" }}\n",
        source = model.source,
        hash = model.hash,
        name = model.name,
        model_crate = path(&skyarm.join("model")),
        controller_crate = path(&skyarm.join("controller")),
    );
    let lib = format!(
        "{header}#![no_std]\n#![allow(clippy::all)]\n\n/// The control law, at the version these kernels were generated for.\npub use skyarm_controller;\npub use skyarm_model;\n\n{body}",
        header = "//! The compiled model: constants, `f64` and `f32` kernels, and `Model` (see\n//! `skyarm_model::Robot`). Generated by `skyarm gen --crate`.\n",
        body = generated.source
    );
    let src = dir.join("src");
    std::fs::create_dir_all(&src).map_err(|e| format!("{}: cannot create: {e}", src.display()))?;
    for (file, text) in [(dir.join("Cargo.toml"), manifest), (src.join("lib.rs"), lib)] {
        if std::fs::read_to_string(&file).is_ok_and(|old| old == text) {
            continue;
        }
        std::fs::write(&file, text).map_err(|e| format!("{}: cannot write: {e}", file.display()))?;
    }
    Ok(())
}
