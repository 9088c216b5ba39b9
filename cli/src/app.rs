//! The `skyarm` command line: arguments and dispatch. The binary (`cli/bin`) installs the
//! compiled models and calls [`main`].

use std::process::ExitCode;

use crate as cli;
use clap::{Parser, Subcommand};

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
    /// Write a starting spec for a URDF robot: the URDF referred to, a rotor section to fill
    /// in, and `skyarm check`'s summary as comments.
    Import {
        /// The URDF file (xacro expanded).
        file: String,
        /// The link that is the flying platform (it and every link fixed to it are the base).
        #[arg(long)]
        base_link: String,
        /// The link whose frame is the end-effector (the arm is the chain down to it).
        #[arg(long)]
        tip_link: String,
        /// Output file (standard output when absent; the URDF is then referred to from the
        /// current directory).
        #[arg(short, long)]
        output: Option<String>,
    },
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
        /// STATES.json: [{"q": [...], "qd": [...]}, ...] (with --derivatives also "qdd"
        /// and "w": the rotor inputs, then the joint torques).
        #[arg(long)]
        states: String,
        /// Also the derivatives of the inverse and forward dynamics (dtau_dq, dtau_dqd,
        /// qdd_fd, dqdd_dq, dqdd_dqd, dqdd_dw; docs/spec.md).
        #[arg(long)]
        derivatives: bool,
    },
    /// Write the Rust module a spec becomes.
    Gen {
        file: String,
        /// Output file (standard output when absent).
        #[arg(short, long, conflicts_with = "krate")]
        output: Option<String>,
        /// Write a standalone no_std crate for this model into DIR instead (a firmware's path
        /// dependency: kernels, `Model`, and the controller re-exported).
        #[arg(long = "crate", value_name = "DIR")]
        krate: Option<String>,
        /// With --crate: the skyarm source tree whose `model/` and `controller/` the crate
        /// depends on (default: where this binary was built).
        #[arg(long, value_name = "DIR", requires = "krate")]
        skyarm_path: Option<String>,
    },
    /// Run experiment 1 (turn in place) or 2 (obstacle) of the paper; results in results/.
    Experiment {
        #[arg(value_parser = clap::value_parser!(u8).range(1..=2))]
        number: u8,
        /// The compiled model to fly (the paper's is tilthex_arm2).
        #[arg(long, default_value = "tilthex_arm2")]
        model: String,
        /// A scenario file (YAML) overriding the simulation defaults.
        #[arg(long)]
        scenario: Option<String>,
        #[arg(long, default_value = "results")]
        out: String,
    },
    /// Monte Carlo robustness study (experiment III); results in OUT/montecarlo.
    Montecarlo {
        #[arg(long, default_value = "tilthex_arm4")]
        model: String,
        #[arg(long, default_value_t = 100)]
        trials: usize,
        /// Uncertainty factors, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "0,1,2,3,5,10,15")]
        k: Vec<f64>,
        /// Study seeds, comma separated; the summary pools them and gives the spread of the
        /// unstable count (evaluation seeds are 1001, 1002, ...; docs/simulation.md).
        #[arg(long, value_delimiter = ',', default_value = "1001")]
        seed: Vec<u64>,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        #[arg(long)]
        scenario: Option<String>,
        #[arg(long, default_value = "results")]
        out: String,
        /// Fly trial INDEX of each condition again, every control step recorded
        /// (OUT/montecarlo/replay_k{k}_trial{INDEX}/: timeseries.csv, run.json and the
        /// replay.html of `skyarm replay`), instead of the study.
        #[arg(long, value_name = "INDEX", conflicts_with = "shard")]
        replay: Option<usize>,
        /// Fly only shard I of N of the study's trials into OUT/montecarlo (config.json,
        /// trials.json, trials.csv); `skyarm merge` joins the shards.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
    },
    /// A run in 3D in the browser: one self-contained HTML page from a run's directory
    /// (timeseries.csv and run.json: an experiment's, or a Monte Carlo replay's), and with
    /// --urdf-out the model as URDF with a joint-state CSV.
    Replay {
        /// The run's directory.
        dir: String,
        /// The page (default DIR/replay.html).
        #[arg(short, long)]
        output: Option<String>,
        /// Also write DIR2/<model>.urdf and DIR2/joint_states.csv.
        #[arg(long, value_name = "DIR2")]
        urdf_out: Option<String>,
    },
    /// Step a compiled model's controller through the measurements of STEPS.json, each
    /// step's command as JSON (cli/src/control.rs gives the file's form).
    Control {
        #[arg(long)]
        model: String,
        #[arg(long)]
        steps: String,
        /// The f32 law on the f32 kernels.
        #[arg(long)]
        f32: bool,
    },
    /// Print the C header of skyarm-capi for the compiled models.
    Header {
        /// Output file (standard output when absent).
        #[arg(short, long)]
        output: Option<String>,
    },
    /// Join the shards of one Monte Carlo study into OUT/montecarlo (the files of an
    /// unsharded run), refusing missing, duplicated or mismatched shards.
    Merge {
        /// Shard directories: each OUT of `montecarlo --shard` (or its montecarlo/).
        #[arg(required = true)]
        dirs: Vec<String>,
        #[arg(long, default_value = "results")]
        out: String,
    },
    /// The main job: experiments I, II and III at the paper's scale, and results/report.md.
    Run {
        #[arg(long, default_value = "results")]
        out: String,
        /// Trials per condition of the Monte Carlo study.
        #[arg(long, default_value_t = 100)]
        trials: usize,
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// The extended studies too: five evaluation seeds, every realistic error, the
        /// paper's controller, the ablations (tens of minutes on 2 cores).
        #[arg(long)]
        full: bool,
    },
    /// Ablations: the default study at k = 10 and the full-uncertainty study at k = 2 with
    /// each addition to the paper removed in turn, with what limits the second study changed,
    /// and with the paper's controller; results in OUT/ablations/summary.json.
    Ablate {
        #[arg(long, default_value = "tilthex_arm4")]
        model: String,
        #[arg(long, default_value_t = 100)]
        trials: usize,
        /// Study seeds, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "1001")]
        seed: Vec<u64>,
        #[arg(long, default_value_t = 0)]
        threads: usize,
        #[arg(long, default_value = "results")]
        out: String,
    },
    /// Stability margins at hover from the linearisation of the closed loop: the spectral
    /// radius of the one-control-period map and its slowest modes, then for each error kind
    /// alone the smallest magnitude at which hover loses stability, and the smallest at which
    /// a start from rest fails within 1.5 s. Assumes hover at the study's start, noise,
    /// quantisation and dropouts off, the law keeping its nominal model; saturation and
    /// manoeuvres are not in it (docs/simulation.md, "Margins").
    Margins {
        #[arg(long, default_value = "tilthex_arm4")]
        model: String,
        /// A scenario file (YAML); with `imu:` the map spans one motion-capture interval.
        #[arg(long)]
        scenario: Option<String>,
        /// A controller variant of `skyarm ablate` (shipped, paper, no_observer, ...), or
        /// `all` for every one (the nominal spectral radius and the margins of each).
        #[arg(long, default_value = "shipped")]
        variant: String,
        /// The rotor whose placement, tilt, k_f and time constant are varied (1-based).
        #[arg(long, default_value_t = 1)]
        rotor: usize,
        /// Print JSON (keys: spectral_radius, modes, margins with value, from_rest, unit, limited_by).
        #[arg(long)]
        json: bool,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Time generated (f64, f32) against numeric dynamics, the controller and simulator steps.
    Bench {
        #[arg(long, default_value = "tilthex_arm4")]
        model: String,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
        #[arg(long, default_value_t = 1000)]
        states: usize,
        #[arg(long, default_value_t = 21)]
        rounds: usize,
    },
    /// Operation counts per quantity before and after optimisation and in the fused kernels,
    /// generation time, and Pinocchio's generated code's counts where bench/pinocchio/run.sh
    /// has run.
    Stats {
        file: String,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// Parses the arguments and runs the command (the compiled models must be installed).
pub fn main() -> ExitCode {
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
        Command::Import { file, base_link, tip_link, output } => import(&file, &base_link, &tip_link, output),
        Command::Eval { spec, model, derivatives, f32, states } => eval(spec, model, derivatives, f32, &states),
        Command::Gen { file, krate: Some(dir), skyarm_path, .. } => gen_crate(&file, &dir, skyarm_path),
        Command::Gen { file, output, .. } => {
            let model = skyarm_spec::load(&file).map_err(|e| e.to_string())?;
            let generated = skyarm_codegen::generate(&model, skyarm_codegen::EmitOptions::default());
            write_or_print(output, &generated.source)
        }
        Command::Experiment { number, model, scenario, out } => experiment(number, &model, scenario.as_deref(), &out),
        Command::Montecarlo { model, trials, k, seed, threads, scenario, out, replay, shard } => {
            let scenario = cli::scenario::load(scenario.as_deref())?;
            let study = cli::run::study(model, trials, k, seed, threads, scenario)?;
            montecarlo(&study, &out, replay, shard)
        }
        Command::Replay { dir, output, urdf_out } => {
            let (output, urdf_out) = (output.as_deref().map(std::path::Path::new), urdf_out.as_deref().map(std::path::Path::new));
            for written in cli::replay::replay(std::path::Path::new(&dir), output, urdf_out)? {
                println!("{}", written.display());
            }
            Ok(())
        }
        Command::Control { model, steps, f32 } => {
            println!("{}", pretty(&cli::control::run(&model, &steps, f32)?)?);
            Ok(())
        }
        Command::Header { output } => {
            let models: Vec<&skyarm_model::registry::ModelInfo> = skyarm_sim::registry::all().iter().map(|m| m.info()).collect();
            write_or_print(output, &cli::header::render(&models))
        }
        Command::Merge { dirs, out } => merge(&dirs, &out),
        Command::Run { out, trials, threads, full } => cli::run::run_all(std::path::Path::new(&out), trials, threads, full),
        Command::Ablate { model, trials, seed, threads, out } => ablate(&model, trials, &seed, threads, &out),
        Command::Bench { model, json, states, rounds } => bench(&model, json, states, rounds),
        Command::Margins { model, scenario, variant, rotor, json, threads } => {
            margins(&model, scenario.as_deref(), &variant, rotor, json, threads)
        }
        Command::Stats { file, json } => {
            let model = skyarm_spec::load(&file).map_err(|e| e.to_string())?;
            let (stats, _) = cli::codegen::stats(&model);
            let pinocchio = cli::pinocchio_ops::find(&model.name)?;
            if json {
                // The counts' keys, and Pinocchio's beside them (null where the harness has not run).
                let mut value = serde_json::to_value(&stats).map_err(|e| e.to_string())?;
                value["pinocchio_codegen"] = serde_json::to_value(&pinocchio).map_err(|e| e.to_string())?;
                println!("{}", pretty(&value)?)
            } else {
                print!("{}", cli::codegen::render(&stats));
                if let Some(p) = &pinocchio {
                    print!("{}", cli::pinocchio_ops::render(p, &stats));
                }
            }
            Ok(())
        }
    }
}

/// `text` into the file `output`, or on standard output without one.
fn write_or_print(output: Option<String>, text: &str) -> Result<(), String> {
    match output {
        Some(path) => std::fs::write(&path, text).map_err(|e| format!("{path}: cannot write: {e}")),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

fn pretty(value: &impl serde::Serialize) -> Result<String, String> {
    serde_json::to_string_pretty(value).map_err(|e| e.to_string())
}

/// `skyarm import`: a starting spec for a URDF robot.
fn import(file: &str, base_link: &str, tip_link: &str, output: Option<String>) -> Result<(), String> {
    let spec = cli::import::import(file, base_link, tip_link, output.as_deref())?;
    match output {
        Some(path) => {
            std::fs::write(&path, spec).map_err(|e| format!("{path}: cannot write: {e}"))?;
            eprintln!("wrote {path}: fill in its rotors, then `skyarm check {path}`");
        }
        None => print!("{spec}"),
    }
    Ok(())
}

/// `skyarm eval`: every quantity (and with `derivatives` the dynamics' derivatives) at the
/// states of `states`, by the reference of a spec or by a compiled model's kernels.
fn eval(spec: Option<String>, model: Option<String>, derivatives: bool, f32: bool, states: &str) -> Result<(), String> {
    let out = match (spec, model, derivatives) {
        (Some(spec), _, true) => {
            let model = skyarm_spec::load(&spec).map_err(|e| e.to_string())?;
            let states = cli::states::read_derivative_states(states, model.nq(), model.nu() + model.joints.len())?;
            pretty(&cli::eval::evaluate_reference_derivatives(&mut skyarm_spec::reference::Reference::new(&model), &states)?)?
        }
        (None, Some(name), true) => {
            let info = cli::eval::compiled_model(&name)?;
            let states = cli::states::read_derivative_states(states, info.nq, info.nu + info.nq - 6)?;
            pretty(&cli::eval::evaluate_generated_derivatives(info, &states, f32)?)?
        }
        (Some(spec), _, false) => {
            let model = skyarm_spec::load(&spec).map_err(|e| e.to_string())?;
            let states = cli::states::read_states(states, model.nq())?;
            pretty(&cli::eval::evaluate_reference(&mut skyarm_spec::reference::Reference::new(&model), &states))?
        }
        (None, Some(name), false) => {
            let info = cli::eval::compiled_model(&name)?;
            let states = cli::states::read_states(states, info.nq)?;
            pretty(&cli::eval::evaluate_generated(info, &states, f32))?
        }
        (None, None, _) => return Err("eval needs --spec FILE or --model NAME".into()),
    };
    println!("{out}");
    Ok(())
}

/// `skyarm gen --crate DIR`: a standalone no_std crate of one model.
fn gen_crate(file: &str, dir: &str, skyarm_path: Option<String>) -> Result<(), String> {
    let model = skyarm_spec::load(file).map_err(|e| e.to_string())?;
    let skyarm = skyarm_path.map_or_else(cli::codegen::default_skyarm_path, std::path::PathBuf::from);
    let absolute = std::path::absolute(&skyarm).map_err(|e| format!("{}: {e}", skyarm.display()))?;
    cli::codegen::write_crate(&model, std::path::Path::new(dir), &absolute)?;
    eprintln!("wrote the crate {} into {dir}", model.name);
    Ok(())
}

/// `skyarm experiment 1|2`.
fn experiment(number: u8, model: &str, scenario: Option<&str>, out: &str) -> Result<(), String> {
    let scenario = cli::scenario::load(scenario)?;
    let dir = std::path::Path::new(out).join(format!("experiment{number}"));
    let outcome = if number == 1 {
        skyarm_sim::experiments::paper::experiment1(&dir, &scenario, model)?
    } else {
        skyarm_sim::experiments::paper::experiment2(&dir, &scenario, model)?
    };
    println!("experiment {}: {}", outcome.name, pretty(&outcome.with)?);
    println!(
        "without {}: max tilt {:.4} rad, min clearance {:?} m, stop {:?}",
        outcome.objective, outcome.without.max_platform_tilt_rad, outcome.without.min_clearance_m, outcome.without.stop
    );
    println!("replay: {}", cli::replay::replay(&dir, None, None)?[0].display());
    println!("results in {}", dir.display());
    Ok(())
}

/// `skyarm montecarlo`: the study, one trial of it again (`--replay`), or one shard.
fn montecarlo(
    study: &skyarm_sim::experiments::montecarlo::Study,
    out: &str,
    replay: Option<usize>,
    shard: Option<String>,
) -> Result<(), String> {
    let dir = std::path::Path::new(out).join("montecarlo");
    if let Some(index) = replay {
        return cli::run::replay(study, index, &dir);
    }
    if let Some(shard) = shard {
        let shard = skyarm_sim::experiments::shard::Shard::parse(&shard)?;
        let start = std::time::Instant::now();
        let n = skyarm_sim::experiments::shard::run_shard(study, shard, &dir, cli::run::progress())?;
        println!("shard {}/{}: {n} trials in {:.1} s into {}", shard.index, shard.count, start.elapsed().as_secs_f64(), dir.display());
        return Ok(());
    }
    let summary = skyarm_sim::experiments::montecarlo::run_study(study, &dir, cli::run::progress())?;
    print!("{}", cli::run::render_study(&summary));
    Ok(())
}

/// `skyarm merge`: the shards of one study joined.
fn merge(dirs: &[String], out: &str) -> Result<(), String> {
    let dirs: Vec<std::path::PathBuf> = dirs
        .iter()
        .map(|d| {
            let d = std::path::PathBuf::from(d);
            if d.join("montecarlo").join("config.json").exists() { d.join("montecarlo") } else { d }
        })
        .collect();
    let out = std::path::Path::new(out).join("montecarlo");
    let summary = skyarm_sim::experiments::shard::merge(&dirs, &out)?;
    println!("merged {} shard directories into {}", dirs.len(), out.display());
    print!("{}", cli::run::render_study(&summary));
    Ok(())
}

/// `skyarm ablate`.
fn ablate(model: &str, trials: usize, seed: &[u64], threads: usize, out: &str) -> Result<(), String> {
    if trials == 0 || seed.is_empty() {
        return Err("--trials must be at least 1 and --seed must name a seed".into());
    }
    let start = std::time::Instant::now();
    let dir = std::path::Path::new(out).join("ablations");
    let a = skyarm_sim::experiments::ablate::run(model, trials, seed, threads, &dir, cli::run::progress())?;
    print!("{}", skyarm_sim::experiments::ablate::table(&a));
    println!("ablations: {} in {:.1} s", dir.join("summary.json").display(), start.elapsed().as_secs_f64());
    Ok(())
}

/// `skyarm margins`.
fn margins(model: &str, scenario: Option<&str>, variant: &str, rotor: usize, json: bool, threads: usize) -> Result<(), String> {
    use skyarm_sim::experiments::ablate::VARIANTS;
    use skyarm_sim::margins::report;
    let scenario = cli::scenario::load(scenario)?;
    if rotor == 0 {
        return Err("--rotor counts from 1".into());
    }
    let chosen: Vec<&skyarm_sim::experiments::ablate::Variant> = if variant == "all" {
        VARIANTS.iter().collect()
    } else {
        let names: Vec<&str> = VARIANTS.iter().map(|v| v.name).collect();
        vec![
            VARIANTS
                .iter()
                .find(|v| v.name == variant)
                .ok_or_else(|| format!("--variant {variant}: not one of all, {}", names.join(", ")))?,
        ]
    };
    if chosen.len() == 1 && !json {
        let v = chosen[0];
        print!("{}", report::render(&report::report(model, &scenario, (v.name != "shipped").then_some(v), rotor - 1, threads)?));
        return Ok(());
    }
    let mut reports = Vec::new();
    for v in chosen {
        let variant = (v.name != "shipped").then_some(v);
        reports.push(report::report(model, &scenario, variant, rotor - 1, threads));
    }
    if json {
        let values: Vec<serde_json::Value> = reports
            .iter()
            .map(|r| match r {
                Ok(r) => serde_json::to_value(r).map_err(|e| e.to_string()),
                Err(e) => Ok(serde_json::json!({ "error": e })),
            })
            .collect::<Result<_, _>>()?;
        let out = if values.len() == 1 { values.into_iter().next().unwrap_or_default() } else { serde_json::Value::Array(values) };
        println!("{}", pretty(&out)?);
    } else {
        for r in &reports {
            match r {
                Ok(r) => print!("{}", report::render(r)),
                Err(e) => println!("{e}"),
            }
        }
    }
    match reports.into_iter().next() {
        Some(Err(e)) if variant != "all" => Err(e),
        _ => Ok(()),
    }
}

/// `skyarm bench`.
fn bench(model: &str, json: bool, states: usize, rounds: usize) -> Result<(), String> {
    if states == 0 || rounds == 0 {
        return Err("--states and --rounds must be at least 1".into());
    }
    let info = cli::eval::compiled_model(model)?;
    let report = cli::bench::bench(info, states, rounds)?;
    if json {
        println!("{}", serde_json::to_string(&report).map_err(|e| e.to_string())?)
    } else {
        print!("{}", cli::bench::render(&report))
    }
    Ok(())
}
