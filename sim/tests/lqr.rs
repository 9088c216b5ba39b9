//! The LQR hover law from the generated linearization (sim/src/lqr.rs, README
//! "Linearization for MPC") brings tilthex_arm4 back from a 10 cm, 10 deg offset with every
//! Sec. 4.1 effect on (parameter errors at k = 1, 4 ms delay, quantization, actuation and
//! sensor noise, rotor dynamics): within 2 cm and 2 deg of hover after 5 s, no rotor clamped
//! on the way. Seeds 1001-1005 (the weights were tuned on 1-5 and 7).

#[test]
fn lqr_recovers_hover_from_an_offset() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let plantable = skyarm_sim::experiments::setup::model("tilthex_arm4").unwrap();
    for seed in 1001..=1005 {
        let scenario = skyarm_sim::Scenario { seed, ..skyarm_sim::Scenario::default() };
        let r = skyarm_sim::lqr::recover_from_offset(&plantable, scenario, 0.10, 10f64.to_radians(), 5.0).unwrap();
        println!("{}", serde_json::to_string(&r).unwrap());
        assert!(r.stop.is_none(), "seed {seed}: stopped: {:?}", r.stop);
        assert!(r.position_error <= 0.02, "seed {seed}: {:.4} m from hover after 5 s", r.position_error);
        assert!(r.attitude_error <= 2f64.to_radians(), "seed {seed}: {:.2} deg from level after 5 s", r.attitude_error.to_degrees());
        assert_eq!(r.rotor_clamps, 0, "seed {seed}: rotor inputs clamped");
    }
}

/// A model compiled without derivative kernels gets a clear error, not a gain.
#[test]
fn a_model_without_derivative_kernels_is_refused() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let plantable = skyarm_sim::experiments::setup::model("tilthex_arm2").unwrap();
    let e = skyarm_sim::lqr::recover_from_offset(&plantable, skyarm_sim::Scenario::default(), 0.1, 0.1, 1.0).unwrap_err();
    assert!(e.to_string().contains("kernels: {derivatives: true}"), "{e}");
}
