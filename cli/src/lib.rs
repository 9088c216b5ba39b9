//! The `skyarm` command line: each subcommand in its own file, errors rendered here once.
//!
//! Depends on skyarm-sim, skyarm-spec, skyarm-codegen, skyarm-model, skyarm-controller and
//! skyarm-study-models; the shipped models come from the binary (`cli/bin`).

pub mod app;
pub mod batched;
pub mod bench;
pub mod check;
pub mod codegen;
pub mod control;
pub mod eval;
pub mod fused;
pub mod header;
pub mod import;
pub mod pinocchio_ops;
pub mod replay;
pub mod run;
pub mod scenario;
pub mod states;
mod timed;

/// Reads a text file with a one-line cause on failure.
pub fn read_text(path: &str) -> Result<String, String> {
    let p = std::path::Path::new(path);
    if p.is_dir() {
        return Err(format!("{path}: is a directory, not a file"));
    }
    std::fs::read_to_string(p).map_err(|e| format!("{path}: cannot read: {e}"))
}

/// The registry entries of the study models (`model-spec/study/`), instantiated here rather
/// than in the binary so that editing a flown spec does not recompile them.
pub fn study_models() -> Vec<Box<dyn skyarm_sim::registry::CompiledModel>> {
    skyarm_sim::compiled_model_entries!(skyarm_study_models)
}
