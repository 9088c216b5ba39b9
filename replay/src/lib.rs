//! A recorded run seen again: `skyarm replay DIR` turns a run's directory (`timeseries.csv` and
//! `run.json`, `skyarm_sim::experiments::record`) into one self-contained HTML page that draws
//! the robot in 3D with its own WebGL renderer (`assets/viewer.js`, no third-party code, nothing
//! from the network), and into a URDF with a joint-state CSV for other viewers.
//!
//! The geometry comes from the model the run names, compiled into the binary: the run records
//! the spec's hash and a replay refuses a model whose spec has changed since.

mod page;
mod scene;
mod table;
mod urdf;

use std::path::{Path, PathBuf};

pub use page::html;
pub use scene::{MAX_FRAMES, stride};
use skyarm_sim::experiments::record::{RunRecord, TIMESERIES};
pub use table::Table;
pub use urdf::write_urdf;

/// A run's directory, read.
pub struct Recording {
    pub dir: PathBuf,
    pub record: RunRecord,
    pub table: Table,
}

impl Recording {
    /// Reads `dir/run.json` and `dir/timeseries.csv`.
    pub fn load(dir: &Path) -> Result<Recording, String> {
        if !dir.is_dir() {
            return Err(format!("{}: not a directory (a run's directory holds {TIMESERIES} and run.json)", dir.display()));
        }
        let record = RunRecord::read(dir)?;
        let table = Table::read(&dir.join(TIMESERIES))?;
        Ok(Recording { dir: dir.to_path_buf(), record, table })
    }

    /// Refuses `model` unless it is the one the run flew (same name and spec hash).
    pub fn check_model(&self, model: &skyarm_spec::Model) -> Result<(), String> {
        let hash = format!("{:016x}", model.hash);
        if model.name != self.record.model || hash != self.record.spec_hash {
            return Err(format!(
                "{}: the run flew `{}` with spec hash {}, this binary's `{}` has {hash} (rebuild with the spec the run used)",
                self.dir.join("run.json").display(),
                self.record.model,
                self.record.spec_hash,
                model.name
            ));
        }
        Ok(())
    }
}
