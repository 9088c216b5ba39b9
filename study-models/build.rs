//! Compiles every `*.yaml` in `model-spec/study/` (or in `$SKYARM_STUDY_MODELS`) as
//! `skyarm-generated` compiles the shipped specs. `skyarm-generated`'s build refuses a name
//! both directories use: this build watches its own directory alone, so that editing a
//! flown spec does not rerun it (and recompile this crate and the CLI behind it).

include!("../generated/build_models.rs");

fn main() {
    compile_models("SKYARM_STUDY_MODELS", "../model-spec/study", None);
}
