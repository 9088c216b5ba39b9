//! The `skyarm` command line: each subcommand in its own file, errors rendered here once.

pub mod app;
pub mod bench;
pub mod check;
pub mod codegen;
pub mod eval;
pub mod header;
pub mod run;
pub mod scenario;
pub mod states;

/// Reads a text file with a one-line cause on failure.
pub fn read_text(path: &str) -> Result<String, String> {
    let p = std::path::Path::new(path);
    if p.is_dir() {
        return Err(format!("{path}: is a directory, not a file"));
    }
    std::fs::read_to_string(p).map_err(|e| format!("{path}: cannot read: {e}"))
}
