//! Compiles every `*.yaml` in `model-spec/models/` (or in `$SKYARM_MODELS`) into a module of
//! closed-form kernels in `OUT_DIR`. A broken spec stops the build with the located message
//! `skyarm check` prints; a file is rewritten only when its contents change. A model name
//! that a study spec (`model-spec/study/`, or `$SKYARM_STUDY_MODELS`) already uses is
//! refused here, in the crate an edit rebuilds anyway.

include!("build_models.rs");

fn main() {
    compile_models("SKYARM_MODELS", "../model-spec/models", Some(("SKYARM_STUDY_MODELS", "../model-spec/study")));
}
