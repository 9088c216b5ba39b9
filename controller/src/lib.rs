//! skyarm's controller crate: the controller of Sec. 3 on the generated kernels, the
//! simulator of Sec. 4.1 on the numeric reference, the experiments of Sec. 5, and the CLI.

pub mod cli;
pub mod control;
pub mod experiments;
pub mod sim;
pub mod trajectory;
