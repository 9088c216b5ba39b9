//! The `skyarm` binary.

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use skyarm_controller::cli;

#[derive(Parser)]
#[command(name = "skyarm", version, about = "Model compiler and controller for fully actuated aerial manipulators")]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a model spec and print a summary (DoF, mass, hover inputs, conditioning).
    Check { file: String },
    /// Evaluate M, c, g, J, Jdot, G_w, p_e, R_e at states and print JSON.
    Eval {
        /// Evaluate this spec with the numeric reference.
        #[arg(long)]
        spec: String,
        /// STATES.json: [{"q": [...], "qd": [...]}, ...]
        #[arg(long)]
        states: String,
    },
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{message}");
            ExitCode::from(1)
        }
    }
}

fn run(args: Args) -> Result<(), String> {
    match args.command {
        Command::Check { file } => {
            let model = skyarm_spec::load(&file).map_err(|e| e.to_string())?;
            print!("{}", cli::check::summary(&model));
            Ok(())
        }
        Command::Eval { spec, states } => {
            let model = skyarm_spec::load(&spec).map_err(|e| e.to_string())?;
            let states = cli::states::read_states(&states, model.nq())?;
            let mut reference = skyarm_spec::reference::Reference::new(&model);
            let out = cli::eval::evaluate_reference(&mut reference, &states);
            println!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
            Ok(())
        }
    }
}
