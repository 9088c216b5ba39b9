use skyarm_controller::control::Controller;
use skyarm_controller::experiments::setup::*;
use skyarm_controller::sim::*;
use skyarm_controller::trajectory::Trajectory;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let level = args.get(1).map_or(true, |a| a == "1");
    let ideal = args.get(2).map_or(true, |a| a == "1");
    let p = model("tilthex_arm2").unwrap();
    let q0 = start_state(&p.model, 1.5, &[0.0, 0.3]);
    let mut c = Controller::new(p.info, &p.model);
    let (pos, rot) = c.end_effector(&q0);
    let traj = Trajectory::TurnInPlace { position: pos, rotation: rot, angle: std::f64::consts::TAU, start: 2.0, duration: 10.0 };
    let mut scenario = if ideal { Scenario::ideal() } else { Scenario::default() };
    if let Ok(off) = std::env::var("OFF") {
        for e in off.split(',') {
            match e {
                "param" => scenario.parameter_errors = false,
                "mass" => scenario.errors.mass = 0.0,
                "length" => scenario.errors.length = 0.0,
                "inertia" => scenario.errors.inertia = 0.0,
                "delay" => scenario.delay = 0.0,
                "quant" => scenario.quantization = false,
                "act" => scenario.actuation_noise = false,
                "sensor" => scenario.sensor_noise = false,
                "rotor" => scenario.rotor_dynamics = false,
                _ => {}
            }
        }
    }
    let run = run(&p, &q0, traj.clone(), RunOptions { scenario, bounds: Bounds::default(), level, obstacles: None, record_every: 250, stop_at_bounds: false });
    for s in &run.samples {
        println!("t {:5.2} perr {:.4} oerr {:.3} base [{:.3} {:.3} {:.3}] rpy [{:.3} {:.3} {:.3}] q [{:.3} {:.3}] w [{:.0} {:.0}]", s.t, s.position_error, s.orientation_error, s.q[0], s.q[1], s.q[2], s.q[3], s.q[4], s.q[5], s.q[6], s.q[7], s.rotor_speeds.iter().cloned().fold(1e9, f64::min), s.rotor_speeds.iter().cloned().fold(0.0, f64::max));
    }
    let s = &run.summary;
    println!("maxpos {:.4} maxori {:.4} tilt {:.3} rot [{:.0},{:.0}] clamps {} stop {:?}", s.max_position_error, s.max_orientation_error, s.max_tilt, s.min_rotor_speed, s.max_rotor_speed, s.rotor_clamps, s.stop);
}
