//! `skyarm import FILE.urdf --base-link B --tip-link T [-o spec.yaml]`: a starting spec for a
//! robot the user already has as URDF. The spec refers to the URDF (it is not copied), adds
//! what a URDF does not describe, the rotors, as a placeholder to replace, and carries
//! `skyarm check`'s summary of the result as comments, so that the first `skyarm check` and
//! build work and show what skyarm made of the file.

use std::path::{Path, PathBuf};

/// The spec text for `urdf_path`, validated as it would be at `spec_path` (where the user
/// will keep it: the URDF is referred to relative to that file's directory).
pub fn import(urdf_path: &str, base_link: &str, tip_link: &str, spec_path: Option<&str>) -> Result<String, String> {
    let text = std::fs::read_to_string(urdf_path).map_err(|e| format!("error: {urdf_path}: cannot read: {e}"))?;
    let urdf = skyarm_spec::urdf::parse(&text, urdf_path).map_err(|errors| skyarm_spec::SpecErrors(errors).to_string())?;
    for (link, flag) in [(base_link, "--base-link"), (tip_link, "--tip-link")] {
        if urdf.link(link).is_none() {
            let names: Vec<&str> = urdf.links.iter().map(|l| l.name.as_str()).collect();
            return Err(format!("error: {flag}: {urdf_path} has no link named {link:?}; its links are: {}", names.join(", ")));
        }
    }
    let spec_file = PathBuf::from(spec_path.unwrap_or("spec.yaml"));
    let reference = relative_to(Path::new(urdf_path), spec_file.parent().unwrap_or(Path::new("")));
    let name = module_name(if urdf.name.is_empty() { "robot" } else { &urdf.name });
    let mut spec = format!(
        "# Written by `skyarm import {urdf_path} --base-link {base_link} --tip-link {tip_link}`.\n\
         # The URDF gives the base and the arm (docs/spec.md, \"From a URDF\"); this file adds the\n\
         # rotors, which a URDF does not describe. Edit, then `skyarm check` this file and put it\n\
         # in model-spec/models/ (or $SKYARM_MODELS) to compile it.\n\
         name: {name}\n\
         urdf:\n  file: {reference}\n  base_link: {base_link}\n  tip_link: {tip_link}\n\
         \x20 # tool: {{xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}}   # the end-effector in {tip_link}'s frame\n\
         # base:   # overrides what the URDF says of {base_link} and the links fixed to it\n\
         #   mass: 2.5\n\
         #   com: [0.0, 0.0, 0.0]      # in {base_link}'s frame\n\
         #   inertia: [ixx, iyy, izz, ixy, ixz, iyz]\n\
         #   damping: [0, 0, 0, 0, 0, 0]\n\
         # FILL IN: the rotors. These numbers are a placeholder (the LAAS Tilt-Hex's: six rotors\n\
         # 0.39 m from {base_link}'s origin, tilted 20 deg alternately), not your platform's.\n\
         # Positions are in {base_link}'s frame, from its origin (docs/spec.md, \"Fields\").\n\
         rotors:\n\
         \x20 k_f: 3.29e-5          # thrust per input, N / (rad/s)^2\n\
         \x20 k_d: 5.06e-7          # drag moment per input, N m / (rad/s)^2\n\
         \x20 u_min: 1.0e4          # squared speed bounds, (rad/s)^2\n\
         \x20 u_max: 4.77e5\n\
         \x20 star: {{count: 6, radius: 0.39, tilt: 0.349, height: 0.0, phase: 0.0}}\n\
         \x20 # or list: [{{position: [x, y, z], axis: [x, y, z], spin: 1}}, ...]\n"
    );
    let model = skyarm_spec::parse_str(&spec, &spec_file.display().to_string()).map_err(|e| e.to_string())?;
    spec += "#\n# skyarm check's summary of this spec as written:\n";
    for line in crate::check::summary(&model).lines() {
        spec += &format!("#   {line}\n");
    }
    Ok(spec)
}

/// `path` relative to `dir` when it lies below it, else absolute.
fn relative_to(path: &Path, dir: &Path) -> String {
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let (path, dir) = (absolute(path), absolute(dir));
    path.strip_prefix(&dir).map_or_else(|_| path.display().to_string(), |p| p.display().to_string())
}

/// A spec name (`[a-z][a-z0-9_]*`, not a keyword) from a URDF robot name.
fn module_name(robot: &str) -> String {
    let mut name: String = robot.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    if !name.starts_with(|c: char| c.is_ascii_lowercase()) {
        name.insert_str(0, "robot_");
    }
    // A keyword would be refused as a module name; the suffix makes any name safe.
    if skyarm_spec::RESERVED_NAMES.contains(&name.as_str()) {
        name += "_robot";
    }
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_names_become_module_names() {
        assert_eq!(module_name("UR5e-Arm"), "ur5e_arm");
        assert_eq!(module_name("3dof"), "robot_3dof");
        assert_eq!(module_name("self"), "self_robot");
    }

    /// The shipped URDF imports into a spec that checks, flies the same arm as the shipped
    /// spec and carries the summary.
    #[test]
    fn the_shipped_urdf_imports() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../model-spec/models");
        let urdf = format!("{dir}/tilthex_arm7_urdf.urdf");
        let out = std::env::temp_dir().join(format!("skyarm-import-{}.yaml", std::process::id()));
        let spec = import(&urdf, "base_link", "tool0", Some(&out.display().to_string())).unwrap();
        std::fs::write(&out, &spec).unwrap();
        let model = skyarm_spec::load(&out).unwrap();
        let shipped = skyarm_spec::load(format!("{dir}/tilthex_arm7_urdf.yaml")).unwrap();
        assert_eq!(model.joints, shipped.joints);
        assert_eq!((model.base_mass, model.base_com), (shipped.base_mass, shipped.base_com));
        assert!(spec.contains("#     degrees of freedom: 13") && spec.contains("held at zero: prop1_spin"), "{spec}");
        let missing = import(&urdf, "base_link", "hand", None).unwrap_err();
        assert!(missing.contains("--tip-link") && missing.contains("tool0"), "{missing}");
    }
}
