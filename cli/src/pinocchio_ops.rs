//! The arithmetic of Pinocchio's generated code for a model, where `bench/pinocchio/run.sh`
//! has counted it (`target/pinocchio/NAME.pinocchio_ops.jsonl` of this workspace, one line
//! per library: CRBA, RNEA, the frame Jacobian), beside skyarm's own counts of `M`,
//! `nonlinear_effects` and `J`: `skyarm stats` prints both.

use serde::{Deserialize, Serialize};

use super::codegen::Stats;

/// One library's counts (`count_ops.py`).
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Counts {
    pub folder: String,
    pub add: f64,
    pub mul: f64,
    pub div: f64,
    pub neg: f64,
    /// sin, cos and other calls.
    pub calls: f64,
}

impl Counts {
    fn arithmetic(&self) -> f64 {
        self.add + self.mul + self.div + self.neg
    }
}

/// Pinocchio's counts for one model, and the file they came from.
#[derive(Clone, Debug, Serialize)]
pub struct PinocchioOps {
    pub file: String,
    pub mass_matrix: Counts,
    pub nonlinear_effects: Counts,
    pub jacobian: Counts,
}

/// The harness's counts for model `name`, `None` where it has not run; a file that does not
/// read as three libraries' counts is an error naming it.
pub fn find(name: &str) -> Result<Option<PinocchioOps>, String> {
    read(&super::codegen::default_skyarm_path().join("target/pinocchio").join(format!("{name}.pinocchio_ops.jsonl")))
}

/// The counts in `path`, `None` where there is no such file.
pub fn read(path: &std::path::Path) -> Result<Option<PinocchioOps>, String> {
    let Ok(text) = std::fs::read_to_string(path) else { return Ok(None) };
    let file = path.display().to_string();
    let counts: Vec<Counts> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).map_err(|e| format!("{file}: {e}")))
        .collect::<Result<_, _>>()?;
    let [mass_matrix, nonlinear_effects, jacobian]: [Counts; 3] =
        counts.try_into().map_err(|c: Vec<Counts>| format!("{file}: {} lines, expected 3 (CRBA, RNEA, frame Jacobian)", c.len()))?;
    Ok(Some(PinocchioOps { file, mass_matrix, nonlinear_effects, jacobian }))
}

/// The comparison table: arithmetic (add, mul, div, neg; sine-cosine calls apart) of each
/// side, skyarm's portable and fused kernels.
pub fn render(p: &PinocchioOps, stats: &Stats) -> String {
    let mut out = format!("against Pinocchio + CppADCodeGen's generated C ({}):\n", p.file);
    out +=
        &format!("{:<18} {:>10} {:>8} {:>12} {:>12} {:>12}\n", "quantity", "pinocchio", "calls", "skyarm", "skyarm fused", "pin / skyarm");
    for (name, c) in [("mass_matrix", &p.mass_matrix), ("nonlinear_effects", &p.nonlinear_effects), ("jacobian", &p.jacobian)] {
        let Some(q) = stats.quantities.iter().find(|q| q.quantity == name) else { continue };
        let skyarm = q.after.add + q.after.mul + q.after.neg + q.after.div;
        let fused = q.fused.map_or(f64::NAN, |f| f.fma + f.add + f.mul + q.after.neg + q.after.div);
        out += &format!(
            "{name:<18} {:>10.0} {:>8.0} {skyarm:>12.0} {fused:>12.0} {:>11.2}x\n",
            c.arithmetic(),
            c.calls,
            c.arithmetic() / skyarm
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::read;

    fn file(name: &str, text: &str) -> std::path::PathBuf {
        let path = std::env::temp_dir().join(format!("skyarm_pinocchio_ops_{}_{name}", std::process::id()));
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn reads_three_libraries_and_refuses_anything_else() {
        let line =
            |f: &str, add: u32| format!("{{\"folder\": \"{f}\", \"add\": {add}, \"mul\": 2, \"div\": 0, \"neg\": 1, \"calls\": 8}}\n");
        let good = file("good", &(line("crba", 10) + &line("rnea", 20) + &line("jac", 30)));
        let ops = read(&good).unwrap().unwrap();
        assert_eq!((ops.mass_matrix.add, ops.nonlinear_effects.add, ops.jacobian.add), (10.0, 20.0, 30.0));
        assert_eq!(ops.jacobian.arithmetic(), 33.0);
        let short = file("short", &line("crba", 10));
        assert!(read(&short).unwrap_err().contains("1 lines, expected 3"));
        let broken = file("broken", "{\"folder\": 1}\n");
        assert!(read(&broken).unwrap_err().contains("skyarm_pinocchio_ops"));
        assert!(read(std::path::Path::new("/nonexistent/x.jsonl")).unwrap().is_none());
        for p in [good, short, broken] {
            std::fs::remove_file(p).unwrap();
        }
    }
}
