//! Compiles every `*.yaml` in `model-spec/models/` (or in `$SKYARM_MODELS`) into a module of
//! closed-form kernels in `OUT_DIR`. A broken spec stops the build with the located message
//! `skyarm check` prints; a file is rewritten only when its contents change.

use std::path::{Path, PathBuf};

fn main() {
    println!("cargo:rerun-if-env-changed=SKYARM_MODELS");
    println!("cargo:rerun-if-env-changed=SKYARM_MAX_LETS");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    let dir = match std::env::var("SKYARM_MODELS") {
        Ok(d) if !d.is_empty() => PathBuf::from(d),
        _ => manifest.join("../model-spec/models"),
    };
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap_or_default());
    if let Err(message) = build(&dir, &out) {
        // The message already names file, line and field; print it as is, then fail.
        eprintln!("{message}");
        std::process::exit(1);
    }
}

fn build(dir: &Path, out: &Path) -> Result<(), String> {
    println!("cargo:rerun-if-changed={}", dir.display());
    let entries = std::fs::read_dir(dir).map_err(|e| format!("skyarm models directory {}: {e}", dir.display()))?;
    let mut files: Vec<PathBuf> =
        entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "yaml" || x == "yml")).collect();
    files.sort();
    let mut names: Vec<String> = Vec::new();
    let mut modules = String::new();
    for file in &files {
        println!("cargo:rerun-if-changed={}", file.display());
        let model = skyarm_spec::load(file).map_err(|e| e.to_string())?;
        if let Some(i) = names.iter().position(|n| *n == model.name) {
            return Err(format!("error: name: two specs name the model {:?}: {} and {}", model.name, files[i].display(), file.display()));
        }
        let generated = skyarm_codegen::generate(&model, options()?);
        let target = out.join(format!("{}.rs", model.name));
        write_if_changed(&target, &generated.source)?;
        modules += &format!(
            "/// Kernels of `{name}`, from `{file}`.\npub mod {name} {{\n    include!(concat!(env!(\"OUT_DIR\"), \"/{name}.rs\"));\n}}\n",
            name = model.name,
            file = file.file_name().map_or(file.display().to_string(), |f| f.to_string_lossy().into_owned()),
        );
        names.push(model.name.clone());
    }
    let list = names.join(", ");
    modules += &format!("registry!({list});\n");
    // For crates that emit code per model (the C interface): `$callback!(model, ...)`.
    modules += &format!(
        "/// Calls `$callback!(model_a, model_b, ..)` with the module name of every compiled model.\n#[macro_export]\nmacro_rules! for_each_model {{\n    ($callback:ident) => {{\n        $callback!({list});\n    }};\n}}\n"
    );
    write_if_changed(&out.join("models.rs"), &modules)
}

/// `SKYARM_MAX_LETS` overrides where long kernels are split (tests use a small value to
/// exercise the splitting on every kernel).
fn options() -> Result<skyarm_codegen::EmitOptions, String> {
    let mut options = skyarm_codegen::EmitOptions::default();
    if let Ok(v) = std::env::var("SKYARM_MAX_LETS") {
        options.max_lets =
            v.parse().ok().filter(|&n: &usize| n > 0).ok_or_else(|| format!("SKYARM_MAX_LETS={v:?} is not a positive whole number"))?;
    }
    Ok(options)
}

fn write_if_changed(path: &Path, text: &str) -> Result<(), String> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return Ok(());
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}
