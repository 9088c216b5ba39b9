//! An LQR hover law from the generated linearization, flown in the simulator with every
//! Sec. 4.1 effect on (README, "Linearization for MPC"): the model's `linearize` kernel at
//! hover, discretized for the control period, a discrete LQR gain with integral action by
//! Riccati iteration (sim/src/lqr.rs), and a flight from a 10 cm, 10 deg offset.
//!
//! Usage: `cargo run --release -p skyarm-sim --example lqr_hover -- [MODEL] [SEED...]`
//! (MODEL defaults to tilthex_arm4, whose spec asks for the derivative kernels; seeds to 1001..1005).

fn main() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("tilthex_arm4", String::as_str);
    let seeds: Vec<u64> = if args.len() > 1 { args[1..].iter().filter_map(|s| s.parse().ok()).collect() } else { (1001..=1005).collect() };
    let plantable = skyarm_sim::experiments::setup::model(name).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2);
    });
    for seed in seeds {
        let scenario = skyarm_sim::Scenario { seed, ..skyarm_sim::Scenario::default() };
        match skyarm_sim::lqr::recover_from_offset(&plantable, scenario, 0.10, 10f64.to_radians(), 5.0) {
            Ok(r) => println!("{}", serde_json::to_string(&r).unwrap_or_default()),
            Err(e) => {
                eprintln!("{name}: {e}");
                std::process::exit(1);
            }
        }
    }
}
