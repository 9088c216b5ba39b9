//! The README's "On a flight computer" example: a control loop on a compiled model, no heap.
//! In a firmware, `robot` is the crate `skyarm gen SPEC.yaml --crate robot` writes; here it
//! is the workspace's compiled tilthex_arm4, so that CI compiles and runs the same lines.

use skyarm_controller::{Controller, Desired, Kernels, Output};
use skyarm_generated::tilthex_arm4 as robot;

fn main() {
    use robot::{Model, NQ, NU};
    // Built once: every buffer is inside, sized by the model's constants.
    let mut controller = Controller::<Model, f32, NQ, NU>::default();
    let mut command = Output::default();
    let mut q = [0.0f32; NQ];
    q[2] = 1.5; // hovering 1.5 m up, level, arm straight
    let qd = [0.0f32; NQ];
    let (p, r) = <Model as Kernels<f32, NQ, NU>>::end_effector(&q);
    let hold = Desired::at_rest(p, r);
    // Each control period: measure (q, qd), step, send command.rotors to the ESCs
    // (squared speeds) and command.joints() to the servos.
    for _ in 0..500 {
        controller.step(&q, &qd, &hold, &mut command).expect("finite measurements, away from pitch 90 deg");
    }
    println!("rotor inputs {:?}, joint torques {:?}", command.rotors, command.joints());
}
