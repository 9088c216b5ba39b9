use skyarm_controller::control::{Controller, Desired};
use skyarm_controller::experiments::setup::*;
use skyarm_spec::reference::{Reference, allocation};
fn main() {
    let p = model("tilthex_arm2").unwrap();
    let q0 = start_state(&p.model, 1.5, &[0.0, 0.3]);
    let mut c = Controller::new(p.info, &p.model);
    c.redundancy.level = None; c.redundancy.joint_limits = None; c.redundancy.obstacles = None;
    let (pos, rot) = c.end_effector(&q0);
    let mut d = Desired { position: pos, velocity: [0.0;3], acceleration: [0.0;3], rotation: rot, angular_velocity: [0.0;3], angular_acceleration: [0.0;3] };
    d.position[0] += 0.01;
    let qd = vec![0.0; 8];
    let cmd = c.step(&q0, &qd, &d).unwrap();
    println!("u {:?} tau {:?} clamped {}", cmd.rotors, cmd.joints, cmd.clamped);
    let mut r = Reference::new(&p.model);
    let mut gw = vec![0.0; 36];
    allocation(&p.model, [0.0; 3], &mut gw);
    let mut tau: Vec<f64> = (0..6).map(|i| (0..6).map(|k| gw[i*6+k]*cmd.rotors[k]).sum()).collect();
    tau.extend(&cmd.joints);
    let qdd = r.forward_dynamics(&q0, &qd, &tau).unwrap();
    let j = r.jacobian(&q0);
    let acc: Vec<f64> = (0..6).map(|i| (0..8).map(|k| j[i*8+k]*qdd[k]).sum()).collect();
    println!("qdd {qdd:?}\nEE acc {acc:?} (want 0.25 in x)");
}
