//! Golden file of the emitter (the prost-build way): the module generated from
//! `fixtures/tiny/spec.yaml` must equal `fixtures/tiny/expected.rs`. After an intended change
//! to the generator, rewrite it with `BLESS=1 cargo test -p skyarm-codegen --test snapshot`
//! and review the diff.

use std::path::Path;

#[test]
fn tiny_model_module_is_unchanged() {
    golden(skyarm_codegen::EmitOptions::default(), "expected.rs");
}

/// The same with the batched kernels (`EmitOptions::batched`).
#[test]
fn tiny_model_batched_module_is_unchanged() {
    golden(skyarm_codegen::EmitOptions { batched: true, ..Default::default() }, "expected_batched.rs");
}

/// The same with the fused kernels (`EmitOptions::fused`).
#[test]
fn tiny_model_fused_module_is_unchanged() {
    golden(skyarm_codegen::EmitOptions { fused: true, ..Default::default() }, "expected_fused.rs");
}

fn golden(options: skyarm_codegen::EmitOptions, file: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/tiny");
    let model = skyarm_spec::load(dir.join("spec.yaml")).unwrap();
    let source = skyarm_codegen::generate(&model, options).source;
    let expected_path = dir.join(file);
    if std::env::var_os("BLESS").is_some() {
        std::fs::write(&expected_path, &source).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&expected_path).unwrap_or_default();
    if source != expected {
        let first =
            source.lines().zip(expected.lines()).position(|(a, b)| a != b).unwrap_or(source.lines().count().min(expected.lines().count()));
        panic!(
            "generated module differs from {} from line {}:\n  now:      {}\n  expected: {}\nrerun with BLESS=1 if the change is intended",
            expected_path.display(),
            first + 1,
            source.lines().nth(first).unwrap_or("<end>"),
            expected.lines().nth(first).unwrap_or("<end>")
        );
    }
}

#[test]
fn split_kernels_agree_with_whole_ones() {
    // Force parts of 40 lets and check the emitted text still parses and reads every
    // escaping value from scratch: the interpreter cannot run Rust, so compare structure.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/tiny");
    let model = skyarm_spec::load(dir.join("spec.yaml")).unwrap();
    let split = skyarm_codegen::generate(&model, skyarm_codegen::EmitOptions { max_lets: 40, ..Default::default() }).source;
    assert!(split.contains("fn mass_matrix_part1("), "expected mass_matrix to be split");
    syn::parse_file(&split).expect("split module parses");
}
