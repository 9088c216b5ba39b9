//! Errors that point into the spec file: file, line, column, the field path
//! (`rotors.star.tilt`, `arm.joints[1].inertia`) and what is wrong, rendered once for
//! people at the edge (CLI, build script) with the offending source line.

use core::fmt;

/// One fault in a spec, located in its file.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError {
    pub file: String,
    /// 1-based; 0 when the fault concerns the whole file (it could not be read).
    pub line: u64,
    pub column: u64,
    /// Dotted path of the field, `(root)` for the document itself.
    pub field: String,
    pub message: String,
    /// The source line, for the snippet.
    pub source_line: Option<String>,
}

/// Every fault found in one spec (validation does not stop at the first).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct SpecErrors(pub Vec<SpecError>);

impl SpecErrors {
    pub fn first(&self) -> &SpecError {
        &self.0[0]
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            // The file as a whole (missing, unreadable): one line says it all.
            return write!(f, "error: {}: {}", self.file, self.message);
        }
        writeln!(f, "error: {}: {}", self.field, self.message)?;
        write!(f, "  --> {}:{}:{}", self.file, self.line, self.column)?;
        if let Some(src) = &self.source_line {
            let number = self.line.to_string();
            let pad = " ".repeat(number.len());
            let caret = " ".repeat(self.column.saturating_sub(1) as usize);
            write!(f, "\n{pad} |\n{number} | {src}\n{pad} | {caret}^")?;
        }
        Ok(())
    }
}

impl fmt::Display for SpecErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let [only] = self.0.as_slice()
            && only.line == 0
        {
            return write!(f, "{only}");
        }
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            writeln!(f, "{e}")?;
        }
        match self.0.len() {
            1 => write!(f, "1 error in the spec"),
            n => write!(f, "{n} errors in the spec"),
        }
    }
}
