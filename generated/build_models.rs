// The build logic shared by every crate of generated kernels (`skyarm-generated` for the
// specs a user flies, `skyarm-study-models` for the models the studies fly besides them):
// each crate's build.rs `include!`s this file and calls `compile_models`.

use std::path::{Path, PathBuf};

/// Compiles every `*.yaml` of `$env` (when set and not empty) or of `default_dir` (relative to
/// the crate) into `OUT_DIR`; `refuse_names_of`: specs whose model names this crate must not
/// reuse (another crate's directory), so that a name finds one model. A broken spec stops
/// the build with its located message.
#[allow(dead_code)]
fn compile_models(env: &str, default_dir: &str, refuse_names_of: Option<(&str, &str)>) {
    println!("cargo:rerun-if-env-changed={env}");
    println!("cargo:rerun-if-env-changed=SKYARM_MAX_LETS");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    let dir_of = |env: &str, default: &str| match std::env::var(env) {
        Ok(d) if !d.is_empty() => PathBuf::from(d),
        _ => manifest.join(default),
    };
    let dir = dir_of(env, default_dir);
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap_or_default());
    let taken = match refuse_names_of {
        Some((other_env, other_dir)) => {
            println!("cargo:rerun-if-env-changed={other_env}");
            names_in(&dir_of(other_env, other_dir))
        }
        None => Ok(Vec::new()),
    };
    if let Err(message) = taken.and_then(|taken| build(&dir, &out, &taken)) {
        // The message already names file, line and field; print it as is, then fail.
        eprintln!("{message}");
        std::process::exit(1);
    }
}

/// The model names of the specs in `dir` (`Err` only where a spec is broken).
fn names_in(dir: &Path) -> Result<Vec<(String, PathBuf)>, String> {
    let mut names = Vec::new();
    for file in spec_files(dir)? {
        println!("cargo:rerun-if-changed={}", file.display());
        names.push((skyarm_spec::load(&file).map_err(|e| e.to_string())?.name, file));
    }
    Ok(names)
}

fn spec_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("skyarm models directory {}: {e}", dir.display()))?;
    let mut files: Vec<PathBuf> =
        entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "yaml" || x == "yml")).collect();
    files.sort();
    Ok(files)
}

fn build(dir: &Path, out: &Path, taken: &[(String, PathBuf)]) -> Result<(), String> {
    println!("cargo:rerun-if-changed={}", dir.display());
    let files = spec_files(dir)?;
    let mut names: Vec<String> = Vec::new();
    let mut modules = String::new();
    for file in &files {
        println!("cargo:rerun-if-changed={}", file.display());
        let model = skyarm_spec::load(file).map_err(|e| e.to_string())?;
        // The URDF is part of the model (its text is compiled in).
        if let Some(urdf) = &model.urdf {
            println!("cargo:rerun-if-changed={}", urdf.file);
        }
        if let Some(i) = names.iter().position(|n| *n == model.name) {
            return Err(format!("error: name: two specs name the model {:?}: {} and {}", model.name, files[i].display(), file.display()));
        }
        if let Some((_, other)) = taken.iter().find(|(n, _)| *n == model.name) {
            return Err(format!("error: name: two specs name the model {:?}: {} and {}", model.name, other.display(), file.display()));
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
    // The crate's `batched` and `fused` features (cargo tells a build script its features
    // this way).
    let feature = |name: &str| std::env::var_os(format!("CARGO_FEATURE_{name}")).is_some();
    let mut options = skyarm_codegen::EmitOptions { batched: feature("BATCHED"), fused: feature("FUSED"), ..Default::default() };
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
