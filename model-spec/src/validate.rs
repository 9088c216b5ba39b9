//! From text to a validated [`Model`]: serde reads the file with locations, then every
//! rule of docs/spec.md is checked and each fault is reported at its line, column and field.
//! Validation collects all faults instead of stopping at the first.

use std::f64::consts::FRAC_PI_2;

use serde_saphyr::{Location, Spanned};

use crate::assemble::{self, Assembled, Body, FrameJoint};
use crate::error::{SpecError, SpecErrors};
use crate::linalg::{Mat3, Pose, Vec3, symmetric_eigenvalues};
use crate::model::{Dh, JointKind, Model, Rotor, UrdfSource, joint_frames};
use crate::raw::*;

/// Reads and validates the spec at `path`.
pub fn load(path: impl AsRef<std::path::Path>) -> Result<Model, SpecErrors> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let whole_file = |message: String| {
        SpecErrors(vec![SpecError { file: file.clone(), line: 0, column: 0, field: "(file)".into(), message, source_line: None }])
    };
    if path.is_dir() {
        return Err(whole_file("is a directory, not a spec file".into()));
    }
    let bytes = std::fs::read(path).map_err(|e| whole_file(format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| whole_file(format!("not UTF-8 text: {e}")))?;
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
    /// The text of `path` (as the spec wrote it) and the name to give it in messages.
    fn read(&self, path: &str, spec_file: &str) -> Result<(String, String), String> {
        match self {
            Files::Disk => {
                let full = std::path::Path::new(spec_file).parent().unwrap_or(std::path::Path::new("")).join(path);
                let shown = full.display().to_string();
                let bytes = std::fs::read(&full).map_err(|e| format!("cannot read the URDF {shown}: {e}"))?;
                let text = String::from_utf8(bytes).map_err(|e| format!("the URDF {shown} is not UTF-8 text: {e}"))?;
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

/// FNV-1a, 64 bit: stable across platforms and Rust versions, unlike `DefaultHasher`.
pub fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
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

    /// The base and arm of a `urdf:` spec: the URDF's text, then the chain between its links.
    fn urdf_arm(&mut self, u: &RawUrdf, files: &Files) -> Option<(Assembled, UrdfSource)> {
        let (text, file) = match files.read(&u.file.value, self.file) {
            Ok(read) => read,
            Err(message) => {
                self.error_at(u.file.referenced, "urdf.file", message);
                return None;
            }
        };
        let urdf = match crate::urdf::parse(&text, &file) {
            Ok(urdf) => urdf,
            Err(errors) => {
                self.errors.extend(errors);
                return None;
            }
        };
        let mut link = |name: &Spanned<String>, field: &str| {
            let found = urdf.link(&name.value);
            if found.is_none() {
                let some: Vec<&str> = urdf.links.iter().take(8).map(|l| l.name.as_str()).collect();
                self.error_at(
                    name.referenced,
                    field,
                    format!("{file} has no link named {:?} (its links: {})", name.value, some.join(", ")),
                );
            }
            found
        };
        let (base, tip) = (link(&u.base_link, "urdf.base_link"), link(&u.tip_link, "urdf.tip_link"));
        let chain = match urdf.chain(base?, tip?) {
            Ok(chain) => chain,
            Err(message) => {
                self.error_at(u.tip_link.referenced, "urdf.tip_link", format!("{message} in {file}"));
                return None;
            }
        };
        let tool = self.pose(&u.tool, "urdf.tool");
        let source = UrdfSource { path: u.file.value.clone(), file, text, held: chain.held };
        Some((assemble::assemble(chain.base, Pose::identity(), chain.joints, tool), source))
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

    fn rotors(&mut self, r: &Spanned<RawRotors>) -> Option<(f64, f64, f64, f64, Vec<Rotor>)> {
        let raw = &r.value;
        let k_f = self.positive(&raw.k_f, "rotors.k_f");
        let k_d = self.non_negative(&raw.k_d, "rotors.k_d");
        let u_min = raw.u_min.as_ref().map_or(0.0, |u| self.non_negative(u, "rotors.u_min"));
        let u_max = raw.u_max.as_ref().map_or(f64::INFINITY, |u| self.positive(u, "rotors.u_max"));
        if let Some(u) = &raw.u_max
            && u_min > u_max
        {
            self.error_at(u.referenced, "rotors.u_max", format!("u_min = {u_min} is greater than u_max = {u_max}"));
        }
        let rotors = match (&raw.star, &raw.list) {
            (Some(star), None) => self.star(star),
            (None, Some(list)) => self.rotor_list(list),
            (Some(star), Some(_)) => {
                self.error_at(star.referenced, "rotors", "give either `star` or `list`, not both".into());
                return None;
            }
            (None, None) => {
                self.error_at(r.referenced, "rotors", "missing the rotor layout: give `star` or `list`".into());
                return None;
            }
        };
        Some((k_f, k_d, u_min, u_max, rotors))
    }

    /// The `star` shorthand of docs/spec.md.
    fn star(&mut self, s: &Spanned<RawStar>) -> Vec<Rotor> {
        let s = &s.value;
        let count = self.positive(&s.count, "rotors.star.count");
        if count.fract() != 0.0 || count > 64.0 {
            self.error_at(s.count.referenced, "rotors.star.count", format!("must be a whole number of rotors from 1 to 64, got {count}"));
            return Vec::new();
        }
        let radius = self.positive(&s.radius, "rotors.star.radius");
        let tilt = self.num(&s.tilt, "rotors.star.tilt");
        if tilt.is_finite() && !(tilt > 0.0 && tilt <= FRAC_PI_2) {
            self.error_at(
                s.tilt.referenced,
                "rotors.star.tilt",
                format!("tilt must be in (0, pi/2] rad, got {tilt} (0 is a coplanar, underactuated rotor set)"),
            );
        }
        let height = s.height.as_ref().map_or(0.0, |h| self.num(h, "rotors.star.height"));
        let phase = s.phase.as_ref().map_or(0.0, |p| self.num(p, "rotors.star.phase"));
        let n = count.max(0.0) as usize;
        (1..=n)
            .map(|i| {
                let beta = (i - 1) as f64 * 2.0 * std::f64::consts::PI / n as f64 + phase;
                let sign = if i % 2 == 1 { 1.0 } else { -1.0 }; // (-1)^(i+1)
                let tilt_rot = Mat3::rotation(0, (sign * tilt).sin(), (sign * tilt).cos());
                let axis = Mat3::rotation(2, beta.sin(), beta.cos()).mul_mat(tilt_rot).column(2);
                Rotor {
                    position: Vec3::new(radius * beta.cos(), radius * beta.sin(), height),
                    axis,
                    spin: -sign,
                    thrust_factor: 1.0,
                    drag_factor: 1.0,
                }
            })
            .collect()
    }

    fn rotor_list(&mut self, list: &Spanned<Vec<Spanned<RawRotor>>>) -> Vec<Rotor> {
        let mut rotors = Vec::new();
        for (i, r) in list.value.iter().enumerate() {
            let field = format!("rotors.list[{i}]");
            let position = self.array::<3>(&r.value.position, &format!("{field}.position"));
            let axis = self.array::<3>(&r.value.axis, &format!("{field}.axis"));
            let spin = self.num(&r.value.spin, &format!("{field}.spin"));
            if spin != 1.0 && spin != -1.0 && spin.is_finite() {
                self.error_at(r.value.spin.referenced, &format!("{field}.spin"), format!("spin must be +1 or -1, got {spin}"));
            }
            let (Some(position), Some(axis)) = (position, axis) else { continue };
            let Some(axis) = Vec3(axis).direction() else {
                self.error_at(r.value.axis.referenced, &format!("{field}.axis"), "thrust axis must not be zero".into());
                continue;
            };
            rotors.push(Rotor { position: Vec3(position), axis, spin, thrust_factor: 1.0, drag_factor: 1.0 });
        }
        rotors
    }

    /// Full actuation: at least six rotors and `G_w` of rank 6 (its rank does not depend on
    /// `eta` away from `cos theta = 0`, since `R_r` and `T(eta)` are invertible there).
    fn actuation(&mut self, model: &Model, r: &Spanned<RawRotors>) {
        let at = r.value.star.as_ref().map(|s| s.referenced).or(r.value.list.as_ref().map(|l| l.referenced)).unwrap_or(r.referenced);
        let n = model.nu();
        if n < 6 {
            self.error_at(
                at,
                "rotors",
                format!("{n} rotors cannot produce 6 independent wrench directions: a fully actuated platform needs at least 6"),
            );
            return;
        }
        let singular = allocation_singular_values(model);
        let (min, max) = (singular[0], singular[5]);
        // A rank-deficient G_w has sigma_min at round-off, ~1e-16 sigma_max; a usable design is
        // far above 1e-9 (the Tilt-Hex has ~1e-2).
        if !(min > 1e-9 * max) {
            self.error_at(at, "rotors", format!("the allocation matrix G_w is rank deficient (singular values {min:.3e} .. {max:.3e}): this rotor layout is not fully actuated"));
        }
    }

    fn arm(&mut self, arm: &RawArm, base: Body) -> Option<Assembled> {
        let mount = self.pose(&arm.mount, "arm.mount");
        let tool = self.pose(&arm.tool, "arm.tool");
        let mut joints = Vec::new();
        let mut ok = true;
        for (i, j) in arm.joints.iter().enumerate() {
            let field = format!("arm.joints[{i}]");
            self.name(&j.value.name, &format!("{field}.name"), true);
            if arm.joints[..i].iter().any(|o| o.value.name.value == j.value.name.value) {
                self.error_at(j.value.name.referenced, &format!("{field}.name"), format!("duplicate joint name {:?}", j.value.name.value));
            }
            match self.joint(&j.value, &field) {
                Some(joint) => joints.push(joint),
                None => ok = false,
            }
        }
        ok.then(|| assemble::assemble(base, mount, joints, tool))
    }

    fn joint(&mut self, j: &RawJoint, field: &str) -> Option<FrameJoint> {
        let f = |k: &str| format!("{field}.{k}");
        let limits = match &j.limits {
            Some(l) => {
                let lim = self.array::<2>(l, &f("limits"))?;
                if lim[0] >= lim[1] {
                    self.error_at(
                        l.referenced,
                        &f("limits"),
                        format!("limits must be [lower, upper] with lower < upper, got [{}, {}]", lim[0], lim[1]),
                    );
                }
                Some(lim)
            }
            None => None,
        };
        let damping = j.damping.as_ref().map_or(0.0, |d| self.non_negative(d, &f("damping")));
        let kind = match j.kind.value {
            RawJointType::Revolute | RawJointType::Continuous => Some(JointKind::Revolute),
            RawJointType::Prismatic => Some(JointKind::Prismatic),
            RawJointType::Fixed => None,
        };
        let limits = if j.kind.value == RawJointType::Continuous { None } else { limits };
        let Geometry { origin, after, dh, body } = match &j.dh {
            Some(dh) => self.dh_joint(j, &dh.value, field)?,
            None => self.frame_joint(j, kind.is_some(), field)?,
        };
        Some(FrameJoint { name: j.name.value.clone(), kind, origin, after, dh, limits, damping, body })
    }

    /// `dh`, `mass`, `com`, `inertia` (docs/spec.md, "Denavit-Hartenberg").
    fn dh_joint(&mut self, j: &RawJoint, dh: &RawDh, field: &str) -> Option<Geometry> {
        let f = |k: &str| format!("{field}.{k}");
        for (given, name) in [
            (j.origin.as_ref().map(|o| o.referenced), "origin"),
            (j.axis.as_ref().map(|a| a.referenced), "axis"),
            (j.inertial.as_ref().map(|i| i.referenced), "inertial"),
        ] {
            if let Some(at) = given {
                self.error_at(
                    at,
                    &f(name),
                    format!("`{name}` belongs to the URDF form of a joint; a joint with `dh` takes `mass`, `com` and `inertia`"),
                );
            }
        }
        let dh = Dh {
            a: self.num(&dh.a, &f("dh.a")),
            alpha: self.num(&dh.alpha, &f("dh.alpha")),
            d: self.num(&dh.d, &f("dh.d")),
            theta: self.num(&dh.theta, &f("dh.theta")),
        };
        let (Some(mass), Some(com), Some(inertia)) = (&j.mass, &j.com, &j.inertia) else {
            let missing = if j.mass.is_none() {
                "mass"
            } else if j.com.is_none() {
                "com"
            } else {
                "inertia"
            };
            self.error_at(
                j.name.referenced,
                field,
                format!("missing field `{missing}` (a joint with `dh` takes `mass`, `com` and `inertia`)"),
            );
            return None;
        };
        let mass = self.positive(mass, &f("mass"));
        let com = self.array::<3>(com, &f("com"));
        let inertia = self.inertia(inertia, &f("inertia"), false);
        Some(Geometry {
            origin: Pose::identity(),
            after: dh.transform(),
            dh: Some(dh),
            body: Body { mass, com: Vec3(com?), inertia: inertia? },
        })
    }

    /// `origin`, `axis`, `inertial` (docs/spec.md, "Joint frames"): `origin * Q`, `Q^T`.
    fn frame_joint(&mut self, j: &RawJoint, moves: bool, field: &str) -> Option<Geometry> {
        let f = |k: &str| format!("{field}.{k}");
        for (given, name) in [
            (j.mass.as_ref().map(|m| m.referenced), "mass"),
            (j.com.as_ref().map(|c| c.referenced), "com"),
            (j.inertia.as_ref().map(|i| i.referenced), "inertia"),
        ] {
            if let Some(at) = given {
                self.error_at(at, &f(name), format!("`{name}` belongs to a joint with `dh`; in the URDF form the link's mass goes in `inertial: {{origin, mass, inertia}}`"));
            }
        }
        let origin = self.pose(&j.origin, &f("origin"));
        let axis = match (&j.axis, moves) {
            (Some(a), true) => {
                let Some(axis) = Vec3(self.array::<3>(a, &f("axis"))?).direction() else {
                    self.error_at(a.referenced, &f("axis"), "joint axis must not be zero".into());
                    return None;
                };
                Some(axis)
            }
            (None, true) => {
                self.error_at(
                    j.name.referenced,
                    field,
                    "missing field `axis` (the joint's axis in its frame, e.g. [0, 0, 1]), or give `dh`".into(),
                );
                return None;
            }
            (_, false) => None,
        };
        let body = match &j.inertial {
            Some(i) => self.inertial(&i.value, &f("inertial"))?,
            None => Body::NONE,
        };
        let (origin, after) = joint_frames(origin, axis);
        Some(Geometry { origin, after, dh: None, body })
    }

    fn inertial(&mut self, i: &RawInertial, field: &str) -> Option<Body> {
        let frame = self.pose(&i.origin, &format!("{field}.origin"));
        let mass = self.non_negative(&i.mass, &format!("{field}.mass"));
        let inertia = self.inertia(&i.inertia, &format!("{field}.inertia"), true)?;
        Some(Body { mass, com: Vec3::zero(), inertia }.moved(frame))
    }
}

/// Names a model may not take: Rust keywords (its module) and the precision submodules.
pub const RESERVED_NAMES: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "static", "struct", "super", "trait",
    "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro", "override", "priv", "try",
    "typeof", "unsized", "virtual", "yield", "f32", "f64",
];

/// A joint's frames (`origin * Z(q) * after`), its DH row if it was one, the link after it.
struct Geometry {
    origin: Pose<f64>,
    after: Pose<f64>,
    dh: Option<Dh>,
    body: Body,
}

/// What is wrong with an inertia tensor about the CoM, if anything: it must be symmetric
/// positive definite (semi-definite, all zero allowed, for a `point_mass`), and its diagonal
/// obey the triangle inequality `ixx + iyy >= izz` (and cyclic), as given in link axes.
/// The diagonal form is the one URDF and CAD tools check; it admits the flat and rod-like
/// bodies (equality) that real arms are made of.
pub(crate) fn inertia_fault(m: &Mat3<f64>, point_mass: bool) -> Option<String> {
    let mut a: Vec<f64> = m.0.iter().flatten().copied().collect();
    let e = symmetric_eigenvalues(&mut a, 3);
    // Round-off of the eigen-solver is ~1e-16 of the largest moment (all zero passes as
    // semi-definite: a point mass).
    let definite = e[0] > 1e-12 * e[2].abs();
    let semi_definite = e[0] >= -1e-12 * e[2].abs();
    if !(definite || (point_mass && semi_definite)) {
        let kind = if point_mass { "positive semi-definite" } else { "positive definite" };
        return Some(format!("inertia tensor must be {kind}; principal moments are {:.6e}, {:.6e}, {:.6e}", e[0], e[1], e[2]));
    }
    let [[xx, _, _], [_, yy, _], [_, _, zz]] = m.0;
    for (p, q, r, names) in [(xx, yy, zz, "ixx + iyy >= izz"), (yy, zz, xx, "iyy + izz >= ixx"), (zz, xx, yy, "izz + ixx >= iyy")] {
        // Equality (a plate, a thin rod) is physical; allow it to round-off of the sum.
        if p + q < r * (1.0 - 1e-12) {
            return Some(format!("breaks the triangle inequality {names}: {p:e} + {q:e} < {r:e} (no real body has this inertia)"));
        }
    }
    None
}

/// Singular values of `G_w(0)`, ascending: square roots of the eigenvalues of `G G^T`.
pub fn allocation_singular_values(model: &Model) -> Vec<f64> {
    let columns: Vec<[f64; 6]> = (0..model.nu())
        .map(|i| {
            let (f, m) = model.body_wrench_per_input(i);
            [f.0[0], f.0[1], f.0[2], m.0[0], m.0[1], m.0[2]]
        })
        .collect();
    let mut gram = [0.0; 36];
    for r in 0..6 {
        for c in 0..6 {
            gram[r * 6 + c] = columns.iter().map(|col| col[r] * col[c]).sum();
        }
    }
    symmetric_eigenvalues(&mut gram, 6).into_iter().map(|l| l.max(0.0).sqrt()).collect()
}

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
