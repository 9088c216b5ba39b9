//! In flight, with every realistic error (`scenarios/full_uncertainty.yaml`: each rotor's lag
//! drawn apart, 5 % per unit of k), the law finds each rotor's time constant from the ESCs'
//! reports (2 rad/s of noise, 4 ms late) on the Monte Carlo study's figure eight: the lead
//! then cancels each rotor's own lag. The bound, 4 % at k = 3 (lags drawn up to 30 % off),
//! is 1.7 times the largest error over the 1,200 rotors of tuning seeds 1 and 2 at k = 3
//! and 5 (`identified_lag.rotorK` against `rotor_lag.rotorK` in `trials.csv`: 2.4 %, the
//! mean 0.4 %); the unit tests in controller/src/rotor_identification.rs hold the estimate
//! itself to 3 % in noise and to round-off without.

use skyarm_sim::Scenario;
use skyarm_sim::experiments::montecarlo::eight;
use skyarm_sim::experiments::setup::{RunOptions, bent_arm, model, run, start_state};

#[test]
fn each_rotors_lag_is_found_in_flight() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let p = model("tilthex_arm4").unwrap();
    let q0 = start_state(&p.model, 1.5, &bent_arm(&p.model));
    let (position, rotation) = p.end_effector(&q0);
    for seed in [11, 12] {
        let scenario = Scenario { seed, uncertainty_k: 3.0, ..Scenario::full_uncertainty() };
        let nominal = scenario.rotor_time_constant;
        let r = run(&p, &q0, eight(position, rotation), RunOptions::new(scenario));
        assert!(r.summary.stop.is_none(), "seed {seed}: stopped: {:?}", r.summary.stop);
        let found = r.identified_time_constants.expect("the identification is on with the ESCs' reports");
        for (k, (tau, drawn)) in found.iter().zip(&r.draw.rotor_lag_factors).enumerate() {
            let truth = nominal * drawn;
            eprintln!("seed {seed} rotor {}: {:.2} ms found, {:.2} ms drawn", k + 1, tau * 1e3, truth * 1e3);
            assert!((tau / truth - 1.0).abs() < 0.04, "seed {seed} rotor {}: {tau} s against {truth} s", k + 1);
        }
    }
}
