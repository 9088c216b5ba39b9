//! skyarm's simulator and experiments (desktop): the plant of Sec. 4.1 on the numeric
//! reference, the controller of `skyarm-controller` flying it through [`flight::Flight`], the
//! paper's experiments I-III, the Monte Carlo study, the report and its figures.
//!
//! Depends on skyarm-spec (the plant), skyarm-model and skyarm-controller; never on the
//! generated kernels (the binary installs them in `registry`).

pub mod controller_config;
pub mod experiments;
pub mod flight;
pub mod flight_states;
pub mod hover;
pub mod lqr;
pub mod margins;
pub mod perturb;
mod plant;
pub mod registry;
mod scenario;
pub mod sensors;
mod simulation;
pub mod support;
pub mod timing;
pub mod trajectory;

pub use controller_config::ControllerConfig;
pub use flight::{Command, Flight, Precision};
pub use perturb::{Draw, ParameterErrors, perturb};
pub use plant::PlantStep;
pub use scenario::{Bounds, Scenario, Stop};
pub use simulation::*;
pub use skyarm_controller::{ControlFault, Settings};

/// The model compiled as `info`, rebuilt from the spec text compiled into the binary (no
/// file is read: the binary runs wherever it is copied).
pub fn compiled_model(info: &skyarm_model::registry::ModelInfo) -> skyarm_spec::Model {
    // The build validated this very text; failing here would be a build-system defect.
    skyarm_spec::parse_compiled(info.spec, &format!("{}.yaml (compiled in)", info.name), info.urdf)
        .unwrap_or_else(|e| panic!("compiled-in spec of {}: {e}", info.name))
}
