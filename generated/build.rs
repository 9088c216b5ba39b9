//! Compiles every `*.yaml` in `model-spec/models/` (or in `$SKYARM_MODELS`) into a module of
//! closed-form kernels in `OUT_DIR`. A broken spec stops the build with the located message
//! `skyarm check` prints; a file is rewritten only when its contents change.

include!("build_models.rs");

fn main() {
    compile_models("SKYARM_MODELS", "../model-spec/models", None);
}
