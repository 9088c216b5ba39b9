//! Compiles every `*.yaml` in `model-spec/study/` (or in `$SKYARM_STUDY_MODELS`) as
//! `skyarm-generated` compiles the shipped specs, refusing a model name that the shipped
//! specs (or `$SKYARM_MODELS`) already use.

include!("../generated/build_models.rs");

fn main() {
    compile_models("SKYARM_STUDY_MODELS", "../model-spec/study", Some(("SKYARM_MODELS", "../model-spec/models")));
}
