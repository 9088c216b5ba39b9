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
        #[arg(long, conflicts_with = "model", required_unless_present = "model")]
        spec: Option<String>,
        /// Evaluate this compiled model with its generated kernels.
        #[arg(long)]
        model: Option<String>,
        /// With --model: use the f32 kernels.
        #[arg(long, requires = "model")]
        f32: bool,
        /// STATES.json: [{"q": [...], "qd": [...]}, ...]
        #[arg(long)]
        states: String,
    },
    /// Write the Rust module a spec becomes.
    Gen {
        file: String,
        /// Output file (standard output when absent).
        #[arg(short, long)]
        output: Option<String>,
    },
    /// Operation counts per quantity before and after optimisation, and generation time.
    Stats {
        file: String,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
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
        Command::Eval { spec, model, f32, states } => {
            let out = match (spec, model) {
                (Some(spec), _) => {
                    let model = skyarm_spec::load(&spec).map_err(|e| e.to_string())?;
                    let states = cli::states::read_states(&states, model.nq())?;
                    cli::eval::evaluate_reference(&mut skyarm_spec::reference::Reference::new(&model), &states)
                }
                (None, Some(name)) => {
                    let info = cli::eval::compiled_model(&name)?;
                    let states = cli::states::read_states(&states, info.nq)?;
                    cli::eval::evaluate_generated(info, &states, f32)
                }
                (None, None) => return Err("eval needs --spec FILE or --model NAME".into()),
            };
            println!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
            Ok(())
        }
        Command::Gen { file, output } => {
            let model = skyarm_spec::load(&file).map_err(|e| e.to_string())?;
            let generated = skyarm_codegen::generate(&model, skyarm_codegen::EmitOptions::default());
            match output {
                Some(path) => std::fs::write(&path, &generated.source).map_err(|e| format!("{path}: cannot write: {e}"))?,
                None => print!("{}", generated.source),
            }
            Ok(())
        }
        Command::Stats { file, json } => {
            let model = skyarm_spec::load(&file).map_err(|e| e.to_string())?;
            let (stats, _) = cli::codegen::stats(&model);
            if json {
                println!("{}", serde_json::to_string_pretty(&stats).map_err(|e| e.to_string())?);
            } else {
                print!("{}", cli::codegen::render(&stats));
            }
            Ok(())
        }
    }
}
