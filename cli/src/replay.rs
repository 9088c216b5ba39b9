//! `skyarm replay DIR`: a run's directory (an experiment's, a Monte Carlo replay's) as one
//! self-contained HTML page, and with `--urdf-out` as URDF and a joint-state CSV
//! (skyarm-replay). The model is the compiled-in one the run names.

use std::path::{Path, PathBuf};

use skyarm_replay::Recording;

/// The page's file name in a run's directory.
pub const PAGE: &str = "replay.html";

/// Writes the page of the run in `dir` to `output` (default `dir/replay.html`), and the URDF
/// and joint states into `urdf_out` when given; returns what it wrote.
pub fn replay(dir: &Path, output: Option<&Path>, urdf_out: Option<&Path>) -> Result<Vec<PathBuf>, String> {
    let rec = Recording::load(dir)?;
    let model =
        skyarm_sim::experiments::setup::model(&rec.record.model).map_err(|e| format!("{}: {e}", dir.join("run.json").display()))?.model;
    let page = output.map_or_else(|| dir.join(PAGE), Path::to_path_buf);
    let html = skyarm_replay::html(&model, &rec)?;
    std::fs::write(&page, html).map_err(|e| format!("{}: cannot write: {e}", page.display()))?;
    let mut written = vec![page];
    if let Some(out) = urdf_out {
        written.extend(skyarm_replay::write_urdf(&model, &rec, out)?);
    }
    Ok(written)
}
