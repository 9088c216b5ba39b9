//! Robots from URDF (docs/spec.md, "From a URDF"): a DH arm written as URDF is the same
//! robot; a robot in the spec's frame form and as URDF is the same robot; the compiled-in
//! text rebuilds the model; the broken-URDF corpus of `tests/bad_urdf/` is refused at its
//! file, line and field.
//!
//! Tolerance 1e-12 relative in the max norm: the two models differ only in how their
//! constant transforms were composed (rpy written and read back, `origin * Q` against a DH
//! row), round-off of ~1e-16 per constant, amplified by at most the chain's few products.

use std::path::{Path, PathBuf};

use skyarm_spec::Model;
use skyarm_spec::export::{spec_with_urdf, urdf_of};
use skyarm_spec::reference::{Reference, allocation};
use skyarm_spec::sample::{Rng, random_frame_specs, random_spec_text, random_state};

const SAME: f64 = 1e-12;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skyarm-urdf-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every quantity of the reference at one state, concatenated per quantity.
fn quantities(model: &Model, q: &[f64], qd: &[f64]) -> Vec<(&'static str, Vec<f64>)> {
    let mut r = Reference::new(model);
    let mut gw = vec![0.0; 6 * model.nu()];
    allocation(model, [q[3], q[4], q[5]], &mut gw);
    let pose = r.end_effector(q);
    vec![
        ("M", r.mass_matrix(q)),
        ("c", r.coriolis(q, qd)),
        ("g", r.gravity(q)),
        ("J", r.jacobian(q)),
        ("Jdot", r.jacobian_dot(q, qd)),
        ("Gw", gw),
        ("pe", pose.pos.0.to_vec()),
        ("Re", pose.rot.0.concat()),
    ]
}

fn same_robot(a: &Model, b: &Model, seed: u64) {
    assert_eq!(a.nq(), b.nq(), "{}: coordinates", a.name);
    let mut rng = Rng::new(seed);
    for _ in 0..40 {
        let (q, qd) = random_state(a, &mut rng, 80f64.to_radians(), 5.0);
        for ((name, x), (_, y)) in quantities(a, &q, &qd).into_iter().zip(quantities(b, &q, &qd)) {
            let scale = x.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
            let err = x.iter().zip(&y).fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
            assert!(err <= SAME * scale, "{}: {name} differs by {err:e} (scale {scale:e})", a.name);
        }
    }
}

/// `model` written as a URDF and a spec referring to it, read back.
fn through_urdf(model: &Model) -> Model {
    let dir = scratch(&model.name);
    std::fs::write(dir.join("robot.urdf"), urdf_of(model)).unwrap();
    let spec = spec_with_urdf(model, &format!("{}_urdf", model.name), "robot.urdf");
    let file = dir.join("spec.yaml");
    std::fs::write(&file, &spec).unwrap();
    skyarm_spec::load(&file).unwrap_or_else(|e| panic!("{e}\n{spec}\n{}", urdf_of(model)))
}

fn shipped(name: &str) -> Model {
    skyarm_spec::load(format!("{}/models/{name}.yaml", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn dh_arms_written_as_urdf_are_the_same_robot() {
    let mut models = vec![shipped("tilthex_arm2"), shipped("tilthex_arm4")];
    let mut rng = Rng::new(23);
    for joints in 0..7 {
        models.push(skyarm_spec::parse_str(&random_spec_text(&mut rng, &format!("random{joints}"), joints), "random").unwrap());
    }
    for model in &models {
        let urdf = through_urdf(model);
        assert_eq!(urdf.joints.len(), model.joints.len());
        assert_eq!(urdf.urdf.as_ref().unwrap().held, Vec::<String>::new());
        same_robot(model, &urdf, model.hash);
    }
}

#[test]
fn a_robot_in_frame_form_and_as_urdf_is_the_same_robot() {
    let mut rng = Rng::new(31);
    for moving in 0..8 {
        let name = format!("frames{moving}");
        let (yaml, urdf_spec, urdf) = random_frame_specs(&mut rng, &name, moving);
        let frames = skyarm_spec::parse_str(&yaml, "frames.yaml").unwrap_or_else(|e| panic!("{e}\n{yaml}"));
        let dir = scratch(&name);
        std::fs::write(dir.join(format!("{name}.urdf")), &urdf).unwrap();
        let from_urdf =
            skyarm_spec::parse_str(&urdf_spec, &dir.join("spec.yaml").display().to_string()).unwrap_or_else(|e| panic!("{e}\n{urdf}"));
        assert_eq!(frames.joints.len(), moving);
        assert!(frames.base_com.norm() > 0.0, "the base's centre of mass is off its frame");
        same_robot(&frames, &from_urdf, moving as u64);
        // And both against the DH-free reference's own identities are in reference_physics.rs.
    }
}

#[test]
fn the_compiled_in_text_rebuilds_the_model() {
    let model = shipped("tilthex_arm7_urdf");
    let urdf = model.urdf.as_ref().expect("a URDF spec");
    assert_eq!(urdf.held, (1..=6).map(|k| format!("prop{k}_spin")).collect::<Vec<_>>());
    assert_eq!(model.joints.len(), 7);
    assert!(model.base_com.norm() > 0.01, "battery and mount move the base's centre of mass: {:?}", model.base_com);
    let rebuilt = skyarm_spec::parse_compiled(&model.text, "compiled", &urdf.text).unwrap();
    assert_eq!(rebuilt.hash, model.hash);
    assert_eq!((rebuilt.joints.clone(), rebuilt.base_com, rebuilt.base_mass), (model.joints.clone(), model.base_com, model.base_mass));
    // The hash covers the URDF: another URDF text, another model.
    let edited = urdf.text.replace("<mass value=\"0.45\"/>", "<mass value=\"0.46\"/>");
    let other = skyarm_spec::parse_compiled(&model.text, "compiled", &edited).unwrap();
    assert_ne!(other.hash, model.hash);
    assert!((other.base_mass - model.base_mass - 0.01).abs() < 1e-12);
}

#[test]
fn the_spec_overrides_what_the_urdf_says_of_the_base() {
    let model = shipped("tilthex_arm7_urdf");
    let urdf = &model.urdf.as_ref().unwrap().text;
    let text =
        model.text.replace("rotors:", "base:\n  mass: 3.0\n  com: [0.0, 0.0, 0.01]\n  inertia: [0.02, 0.02, 0.03, 0.0, 0.0, 0.0]\nrotors:");
    let over = skyarm_spec::parse_compiled(&text, "over.yaml", urdf).unwrap();
    assert_eq!((over.base_mass, over.base_com.0), (3.0, [0.0, 0.0, 0.01]));
    assert_eq!(over.base_inertia.0[2][2], 0.03);
    assert_eq!(over.joints, model.joints);
}

fn header<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    text.lines().find_map(|l| l.split_once(key)).map(|(_, s)| s.trim().trim_end_matches("-->").trim())
}

/// Each file of `tests/bad_urdf/` says what it must be refused with in comments:
/// `expect-field:`, `expect-message:`, optionally `spec-base:` / `spec-tip:` (the links the
/// spec names) and `expect-in: spec` when the fault is the spec's; `here` marks the line.
#[test]
fn every_broken_urdf_is_refused_at_its_file_line_and_field() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_urdf");
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == "urdf")).collect();
    files.sort();
    assert!(files.len() >= 15, "the corpus has {} URDFs", files.len());
    let rotors = "rotors:\n  k_f: 3.29e-5\n  k_d: 5.06e-7\n  star: {count: 6, radius: 0.39, tilt: 0.349, height: 0.0, phase: 0.0}\n";
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let field = header(&text, "expect-field:").unwrap_or_else(|| panic!("{name}: no expect-field"));
        let message = header(&text, "expect-message:").unwrap_or_else(|| panic!("{name}: no expect-message"));
        let base = header(&text, "spec-base:").unwrap_or("base");
        let tip = header(&text, "spec-tip:").unwrap_or("tip");
        let in_spec = header(&text, "expect-in:") == Some("spec");
        let spec = format!("name: bad\nurdf:\n  file: {}\n  base_link: {base}\n  tip_link: {tip}\n{rotors}", path.display());
        let spec_file = scratch("bad").join(format!("{name}.yaml"));
        std::fs::write(&spec_file, &spec).unwrap();
        let result = std::panic::catch_unwind(|| skyarm_spec::load(&spec_file));
        let errors = match result {
            Ok(Err(e)) => e,
            Ok(Ok(_)) => panic!("{name}: accepted a broken URDF"),
            Err(_) => panic!("{name}: validation panicked"),
        };
        let first = errors.first();
        let rendered = errors.to_string();
        assert_eq!(first.field, field, "{name}: wrong field\n{rendered}");
        assert!(first.message.contains(message), "{name}: message lacks {message:?}\n{rendered}");
        assert!(first.column > 0, "{name}: no column\n{rendered}");
        if in_spec {
            assert_eq!(first.file, spec_file.display().to_string(), "{name}: the fault is the spec's\n{rendered}");
            let line = spec.lines().position(|l| l.contains(&format!(": {tip}")) || l.contains(&format!(": {base}"))).unwrap() as u64 + 1;
            assert!(first.line >= 2 && first.line <= line.max(5), "{name}: wrong spec line\n{rendered}");
        } else {
            let line = text
                .lines()
                .position(|l| l.contains("<!-- here"))
                .map(|i| i as u64 + 1)
                .unwrap_or_else(|| panic!("{name}: no here marker"));
            assert_eq!(first.file, path.display().to_string(), "{name}: wrong file\n{rendered}");
            assert_eq!(first.line, line, "{name}: wrong line\n{rendered}");
            assert!(rendered.contains(&format!("{name}:{line}:")), "{name}: rendering lacks file:line\n{rendered}");
        }
    }
}
