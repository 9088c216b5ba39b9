//! skyarm's controller crate: the command line, and (to come) the controller, simulator and
//! experiments built on the generated kernels.

pub mod cli;
