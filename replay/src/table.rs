//! A run's `timeseries.csv` read by column name: the header names every column, so a reader
//! does not depend on their order or on columns it does not use (the IMU suite's, say).

use std::path::Path;

/// The numbers of a CSV with a header row.
pub struct Table {
    /// The file, for messages.
    pub file: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Reads `path`; a row of the wrong width or a cell that is not a number is named by its
    /// line and column.
    pub fn read(path: &Path) -> Result<Table, String> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: {e}"))?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| format!("{file}:1: empty (a run's time series has a header row)"))?
            .split(',')
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                return Err(format!("{file}:{}: {} cells, the header has {}", i + 2, cells.len(), header.len()));
            }
            let row = cells
                .iter()
                .zip(&header)
                .map(|(c, name)| c.parse::<f64>().map_err(|_| format!("{file}:{}: column `{name}`: `{c}` is not a number", i + 2)))
                .collect::<Result<Vec<f64>, String>>()?;
            rows.push(row);
        }
        if rows.is_empty() {
            return Err(format!("{file}:2: no samples (the run recorded none)"));
        }
        Ok(Table { file, header, rows })
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Result<usize, String> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{}:1: no column `{name}` (written by skyarm since the replay's columns were added)", self.file))
    }

    /// The indices of `q0 .. q{nq-1}`, the generalized coordinates.
    pub fn coordinates(&self, nq: usize) -> Result<Vec<usize>, String> {
        self.columns((0..nq).map(|k| format!("q{k}")))
    }

    /// The indices of the columns `names`.
    pub fn columns(&self, names: impl Iterator<Item = String>) -> Result<Vec<usize>, String> {
        names.map(|n| self.column(&n)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table_of(text: &str) -> Result<Table, String> {
        let dir = std::env::temp_dir().join(format!("skyarm-replay-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("t{}.csv", skyarm_spec::fnv1a(text)));
        std::fs::write(&path, text).unwrap();
        Table::read(&path)
    }

    #[test]
    fn columns_are_found_by_name() {
        let t = table_of("t,q0,q1\n0.0,1.5,2\n0.01,1.25,-3e-2\n").unwrap();
        assert_eq!(t.column("q1").unwrap(), 2);
        assert_eq!(t.rows[1], vec![0.01, 1.25, -0.03]);
        let missing = t.column("rotor1_clamped").unwrap_err();
        assert!(
            missing.ends_with(".csv:1: no column `rotor1_clamped` (written by skyarm since the replay's columns were added)"),
            "{missing}"
        );
    }

    #[test]
    fn bad_cells_are_located() {
        let e = table_of("t,q0\n0.0,1\n0.1,abc\n").err().unwrap();
        assert!(e.ends_with(":3: column `q0`: `abc` is not a number"), "{e}");
        let e = table_of("t,q0\n0.0,1,2\n").err().unwrap();
        assert!(e.ends_with(":2: 3 cells, the header has 2"), "{e}");
        let e = table_of("t,q0\n").err().unwrap();
        assert!(e.ends_with(":2: no samples (the run recorded none)"), "{e}");
    }
}
