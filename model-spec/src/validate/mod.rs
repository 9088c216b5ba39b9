//! From text to a validated [`Model`]: serde reads the file with locations, then every
//! rule of docs/spec.md is checked and each fault is reported at its line, column and field.
//! Validation collects all faults instead of stopping at the first.

use serde_saphyr::{Location, Spanned};

mod arm;
mod rotors;

pub use rotors::allocation_singular_values;

use crate::assemble::{self, Body, inertia_fault};
use crate::error::{SpecError, SpecErrors};
use crate::linalg::{Mat3, Pose, Vec3};
use crate::model::Model;
use crate::raw::*;
use crate::source::{fnv1a, read_text};

/// Reads and validates the spec at `path` (a regular file of at most 16 MiB:
/// `source::read_text`).
pub fn load(path: impl AsRef<std::path::Path>) -> Result<Model, SpecErrors> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = read_text(path, "spec").map_err(|e| {
        SpecErrors(vec![SpecError { file: file.clone(), line: 0, column: 0, field: "(file)".into(), message: e.0, source_line: None }])
    })?;
    parse_str(&text, &file)
}

/// Parses and validates spec text; `file` names it in messages, and a URDF it refers to is
/// read relative to `file`'s directory.
pub fn parse_str(text: &str, file: &str) -> Result<Model, SpecErrors> {
    parse_with(text, file, &Files::Disk)
}

/// Parses spec text whose URDF (if it refers to one) is `urdf`, not a file: how a binary
/// rebuilds a compiled model from its `SPEC` and `URDF` constants.
pub fn parse_compiled(text: &str, file: &str, urdf: &str) -> Result<Model, SpecErrors> {
    parse_with(text, file, &Files::Compiled(urdf))
}

/// Where the files a spec refers to come from.
enum Files<'a> {
    Disk,
    Compiled(&'a str),
}

impl Files<'_> {
    /// The text of `path` (as the spec wrote it, relative to the spec's directory) and the
    /// name to give it in messages.
    fn read(&self, path: &str, spec_file: &str) -> Result<(String, String), String> {
        match self {
            Files::Disk => {
                let full = std::path::Path::new(spec_file).parent().unwrap_or(std::path::Path::new("")).join(path);
                let shown = full.display().to_string();
                let text = read_text(&full, "URDF").map_err(|e| format!("{shown}: {e}"))?;
                Ok((text, shown))
            }
            Files::Compiled(text) => Ok((text.to_string(), format!("{path} (compiled in)"))),
        }
    }
}

fn parse_with(text: &str, file: &str, files: &Files) -> Result<Model, SpecErrors> {
    let mut checker = Checker { file, lines: text.lines().collect(), errors: Vec::new() };
    let raw = checker.deserialize(text)?;
    let model = checker.model(&raw, text, files);
    match model {
        Some(m) if checker.errors.is_empty() => Ok(m),
        _ => Err(SpecErrors(checker.errors)),
    }
}

struct Checker<'a> {
    file: &'a str,
    lines: Vec<&'a str>,
    errors: Vec<SpecError>,
}

impl Checker<'_> {
    fn error_at(&mut self, at: Location, field: &str, message: String) {
        let line = at.line();
        let source_line = (line as usize).checked_sub(1).and_then(|i| self.lines.get(i)).map(|s| s.to_string());
        self.errors.push(SpecError {
            file: self.file.to_string(),
            line,
            column: at.column(),
            field: field.to_string(),
            message,
            source_line,
        });
    }

    fn deserialize(&mut self, text: &str) -> Result<RawSpec, SpecErrors> {
        let mut path = String::new();
        let result = serde_saphyr::with_deserializer_from_str(text, |de| {
            serde_path_to_error::deserialize(de).map_err(|e| {
                path = strip_spanned(&e.path().to_string());
                e.into_inner()
            })
        });
        result.map_err(|e| {
            let blank = text.lines().all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'));
            if blank {
                let last = text.lines().count().max(1) as u64;
                let source_line = text.lines().last().map(str::to_string);
                let message = "the file is empty: a spec needs at least `name`, `base` and `rotors`".to_string();
                self.errors.push(SpecError {
                    file: self.file.to_string(),
                    line: last,
                    column: 1,
                    field: "(root)".into(),
                    message,
                    source_line,
                });
                return SpecErrors(std::mem::take(&mut self.errors));
            }
            let at = e.location().unwrap_or(Location::UNKNOWN);
            // A mis-indented key at or just after the parser's complaint is its cause: say
            // which line and which key above it, which the parser's message does not.
            if let Some(f) = crate::indentation::fault(text).filter(|f| f.line <= at.line() + 1) {
                let source_line = (f.line as usize).checked_sub(1).and_then(|i| self.lines.get(i)).map(|s| s.to_string());
                let message = format!("indentation: {}", f.message);
                self.errors.push(SpecError {
                    file: self.file.to_string(),
                    line: f.line,
                    column: f.column,
                    field: f.field,
                    message,
                    source_line,
                });
                return SpecErrors(std::mem::take(&mut self.errors));
            }
            let field = if path.is_empty() || path == "." { "(root)".to_string() } else { path };
            self.error_at(at, &field, first_line_of_cause(&e.to_string()));
            SpecErrors(std::mem::take(&mut self.errors))
        })
    }

    /// A finite number.
    fn num(&mut self, v: &Num, field: &str) -> f64 {
        if !v.value.is_finite() {
            self.error_at(v.referenced, field, format!("must be a finite number, got {}", v.value));
        }
        v.value
    }

    fn positive(&mut self, v: &Num, field: &str) -> f64 {
        let x = self.num(v, field);
        if x.is_finite() && x <= 0.0 {
            self.error_at(v.referenced, field, format!("must be positive, got {x}"));
        }
        x
    }

    fn non_negative(&mut self, v: &Num, field: &str) -> f64 {
        let x = self.num(v, field);
        if x.is_finite() && x < 0.0 {
            self.error_at(v.referenced, field, format!("must not be negative, got {x}"));
        }
        x
    }

    /// A list of exactly `N` finite numbers.
    fn array<const N: usize>(&mut self, v: &Vector, field: &str) -> Option<[f64; N]> {
        if v.value.len() != N {
            self.error_at(v.referenced, field, format!("must have {N} numbers, got {}", v.value.len()));
            return None;
        }
        let mut out = [0.0; N];
        let mut ok = true;
        for (k, x) in v.value.iter().enumerate() {
            out[k] = self.num(x, &format!("{field}[{k}]"));
            ok &= out[k].is_finite();
        }
        ok.then_some(out)
    }

    /// An inertia tensor about the CoM (see [`inertia_fault`]); `point_mass` admits a body
    /// with no extent (all moments zero), as a URDF-form link may be.
    fn inertia(&mut self, v: &Vector, field: &str, point_mass: bool) -> Option<Mat3<f64>> {
        let i = self.array::<6>(v, field)?;
        let m = Mat3::from_inertia(i);
        match inertia_fault(&m, point_mass) {
            Some(message) => {
                self.error_at(v.referenced, field, message);
                None
            }
            None => Some(m),
        }
    }

    fn name(&mut self, v: &Spanned<String>, field: &str, allow_upper: bool) {
        let s = &v.value;
        // The model's name becomes a Rust module: it must not be a keyword.
        if !allow_upper && RESERVED_NAMES.contains(&s.as_str()) {
            self.error_at(v.referenced, field, format!("name {s:?} is reserved in Rust and cannot name the generated module"));
            return;
        }
        let mut chars = s.chars();
        let first_ok = chars.next().is_some_and(|c| c.is_ascii_lowercase() || (allow_upper && c.is_ascii_uppercase()));
        let rest_ok = chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || (allow_upper && c.is_ascii_uppercase()));
        if !(first_ok && rest_ok) {
            let pattern = if allow_upper { "[A-Za-z][A-Za-z0-9_]*" } else { "[a-z][a-z0-9_]*" };
            self.error_at(v.referenced, field, format!("name {s:?} must match {pattern}"));
        }
    }

    fn pose(&mut self, v: &Option<Spanned<RawPose>>, field: &str) -> Pose<f64> {
        let Some(p) = v else { return Pose::identity() };
        let xyz = p.value.xyz.as_ref().and_then(|x| self.array::<3>(x, &format!("{field}.xyz"))).unwrap_or([0.0; 3]);
        let rpy = p.value.rpy.as_ref().and_then(|x| self.array::<3>(x, &format!("{field}.rpy"))).unwrap_or([0.0; 3]);
        Pose { rot: Mat3::from_rpy(rpy), pos: Vec3(xyz) }
    }

    fn model(&mut self, raw: &RawSpec, text: &str, files: &Files) -> Option<Model> {
        self.name(&raw.name, "name", false);
        let gravity = match &raw.gravity {
            Some(g) => self.array::<3>(g, "gravity").unwrap_or([0.0; 3]),
            None => [0.0, 0.0, -9.81],
        };
        // In the file's order: the base, its damping, the rotors, the arm.
        let plain_base = if raw.urdf.is_none() { self.base(raw) } else { None };
        let base_damping = match raw.base.as_ref().and_then(|b| b.value.damping.as_ref()) {
            Some(d) => self.damping_vector(d, "base.damping"),
            None => [0.0; 6],
        };
        let rotors = self.rotors(&raw.rotors);
        let (arm, urdf) = match (&raw.arm, &raw.urdf) {
            (Some(_), Some(urdf)) => {
                self.error_at(
                    urdf.referenced,
                    "urdf",
                    "give either `arm` (the joints in the spec) or `urdf` (the robot from a URDF file), not both".into(),
                );
                return None;
            }
            (_, Some(urdf)) => {
                let (arm, source) = self.urdf_arm(&urdf.value, files)?;
                (arm, Some(source))
            }
            (Some(arm), None) => (self.arm(&arm.value, plain_base?)?, None),
            (None, None) => (assemble::assemble(plain_base?, Pose::identity(), Vec::new(), Pose::identity()), None),
        };
        let base = self.base_overrides(raw, arm.base);
        let (k_f, k_d, u_min, u_max, rotors) = rotors?;
        let hash = match &urdf {
            // Both texts, so that editing either makes a new model.
            Some(u) => fnv1a(&format!("{text}\0{}", u.text)),
            None => fnv1a(text),
        };
        let model = Model {
            name: raw.name.value.clone(),
            hash,
            text: text.to_string(),
            source: self.file.to_string(),
            urdf,
            gravity: Vec3(gravity),
            base_mass: base.mass,
            base_inertia: base.inertia,
            base_com: base.com,
            base_damping,
            k_f,
            k_d,
            u_min,
            u_max,
            rotors,
            mount: arm.mount,
            tool: arm.tool,
            joints: arm.joints,
            derivative_kernels: raw.kernels.as_ref().and_then(|k| k.value.derivatives).unwrap_or(false),
        };
        if self.errors.is_empty() {
            self.actuation(&model, &raw.rotors);
        }
        if self.errors.is_empty() {
            self.moves_mass(&model, raw);
        }
        Some(model)
    }

    /// The base of a spec without a URDF: `base.mass` and `base.inertia` are required.
    fn base(&mut self, raw: &RawSpec) -> Option<Body> {
        let Some(base) = &raw.base else {
            self.error_at(
                raw.name.referenced,
                "base",
                "missing field `base` (the platform's mass and inertia; only a spec with `urdf` may leave it out)".into(),
            );
            return None;
        };
        let b = &base.value;
        let (Some(mass), Some(inertia)) = (&b.mass, &b.inertia) else {
            let missing = if b.mass.is_none() { "mass" } else { "inertia" };
            self.error_at(base.referenced, "base", format!("missing field `{missing}`"));
            return None;
        };
        let mass = self.positive(mass, "base.mass");
        let inertia = self.inertia(inertia, "base.inertia", false);
        let com = b.com.as_ref().and_then(|c| self.array::<3>(c, "base.com")).unwrap_or([0.0; 3]);
        Some(Body { mass, com: Vec3(com), inertia: inertia? })
    }

    /// With a URDF, `base.mass`, `base.inertia` and `base.com` override what it says; the
    /// merged base must then be a body (positive mass, positive definite inertia).
    fn base_overrides(&mut self, raw: &RawSpec, mut body: Body) -> Body {
        if raw.urdf.is_none() {
            return body;
        }
        let at = raw.base.as_ref().map_or(raw.urdf.as_ref().map_or(raw.name.referenced, |u| u.referenced), |b| b.referenced);
        if let Some(b) = &raw.base {
            if let Some(m) = &b.value.mass {
                body.mass = self.positive(m, "base.mass");
            }
            if let Some(i) = &b.value.inertia
                && let Some(i) = self.inertia(i, "base.inertia", false)
            {
                body.inertia = i;
            }
            if let Some(c) = &b.value.com
                && let Some(c) = self.array::<3>(c, "base.com")
            {
                body.com = Vec3(c);
            }
        }
        if !(body.mass > 0.0) {
            self.error_at(at, "base", format!("the base link and the links fixed to it have no mass ({}): give `base.mass`", body.mass));
        } else if let Some(fault) = inertia_fault(&body.inertia, false) {
            self.error_at(at, "base", format!("the base link and the links fixed to it: {fault}; give `base.inertia`"));
        }
        body
    }

    /// Every joint moves something: the inertia matrix is positive definite at `q = 0` and at
    /// a turned pose (a massless last link would leave a joint nothing to accelerate).
    fn moves_mass(&mut self, model: &Model, raw: &RawSpec) {
        let mut reference = crate::reference::Reference::new(model);
        let nq = model.nq();
        for q in [vec![0.0; nq], (0..nq).map(|k| if k >= 3 { 0.1 + 0.3 * k as f64 } else { 0.0 }).collect()] {
            let mut m = reference.mass_matrix(&q);
            let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            // Round-off of M is ~1e-16 of its largest entry; a joint that moves a real body is
            // many orders above 1e-12 of it.
            let weakest = (6..nq).find(|&k| !(m[k * nq + k] > 1e-12 * scale));
            let singular = crate::reference::cholesky_solve(&mut m, nq, &mut vec![1.0; nq]).is_err();
            if singular || weakest.is_some() {
                let name = weakest.map_or("a joint".to_string(), |k| format!("joint {:?}", model.joints[k - 6].name));
                let at = raw.arm.as_ref().map(|a| a.referenced).or(raw.urdf.as_ref().map(|u| u.referenced)).unwrap_or(raw.name.referenced);
                let field = if raw.urdf.is_some() { "urdf" } else { "arm" };
                self.error_at(
                    at,
                    field,
                    format!("{name} moves no mass: the inertia matrix is singular (give the links after it mass and inertia)"),
                );
                return;
            }
        }
    }

    fn damping_vector(&mut self, d: &Vector, field: &str) -> [f64; 6] {
        let values = self.array::<6>(d, field).unwrap_or([0.0; 6]);
        if let Some(k) = values.iter().position(|&x| x < 0.0) {
            self.error_at(d.value[k].referenced, &format!("{field}[{k}]"), format!("damping must not be negative, got {}", values[k]));
        }
        values
    }
}

/// Names a model may not take: Rust keywords (its module) and the precision submodules.
pub const RESERVED_NAMES: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "static", "struct", "super", "trait",
    "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro", "override", "priv", "try",
    "typeof", "unsized", "virtual", "yield", "f32", "f64",
];

/// serde-saphyr appends a source snippet to its messages; ours renders its own.
fn first_line_of_cause(message: &str) -> String {
    let line = message.lines().next().unwrap_or(message);
    let cause = line.strip_prefix("error: ").unwrap_or(line);
    // "line 5 column 3: unknown field ..." -> "unknown field ..."
    match cause.split_once(": ") {
        Some((head, rest)) if head.starts_with("line ") => rest.to_string(),
        _ => cause.to_string(),
    }
}

/// `Spanned<T>` shows up in serde paths as a `value` field: `arm.value.joints.value[0]`
/// is the user's `arm.joints[0]` (no field of the schema is called `value`).
fn strip_spanned(path: &str) -> String {
    let mut out = String::new();
    for segment in path.split('.') {
        let rest = segment.strip_prefix("value").unwrap_or(segment);
        // `?` stands for a map key serde could not name (a duplicate key, say).
        if rest.is_empty() || rest == "?" {
            continue;
        }
        if !out.is_empty() && !rest.starts_with('[') {
            out.push('.');
        }
        out.push_str(rest);
    }
    out
}
