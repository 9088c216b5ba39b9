//! The `skyarm` binary: the one crate that depends on the generated kernels besides the
//! tests (the study models' come through `skyarm_cli::study_models`). It installs every compiled model (instantiating the generic controller and
//! benchmark for each) and runs the command line, so that editing a spec recompiles the
//! kernels and this file only (README, "Edit and rebuild").
//!
//! Depends on skyarm-cli, skyarm-sim and skyarm-generated.

fn main() -> std::process::ExitCode {
    // A reader that closes the pipe early (`skyarm gen SPEC | head`) ends the program as it
    // ends any Unix filter, instead of a panic in `print!`: Rust starts with SIGPIPE ignored.
    #[cfg(unix)]
    // SAFETY: first thing in main, before any thread exists; SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    skyarm_sim::install_compiled_models!(skyarm_generated, extra: skyarm_cli::study_models());
    skyarm_cli::app::main()
}
