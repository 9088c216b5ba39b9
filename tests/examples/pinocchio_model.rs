//! The chain of a spec as Pinocchio builds it (bench/pinocchio/harness.cpp reads it): the
//! floating base as the one-DoF joints PX PY PZ RZ RY RX (the spec's coordinates, docs/spec.md;
//! Pinocchio's joint order puts psi before theta before phi), the base body on the last, then
//! one revolute-z or prismatic-z joint per arm joint (`T(q) = origin * Z(q) * after`,
//! docs/spec.md) whose placement is the previous joint's `after` times its own `origin` (the
//! mount for the first), each link's inertia moved into its joint's frame, and the
//! end-effector frame. One line per item, numbers in full precision (`{:e}` round-trips f64):
//!
//! `model NAME NQ` / `gravity gx gy gz` / `base m c(3) I(row-major 9)` /
//! `joint RZ|PZ R(9) p(3) m c(3) I(9)` / `tool R(9) p(3)`.
//!
//! Usage: `cargo run --release -p skyarm-tests --example pinocchio_model -- SPEC.yaml`.

use skyarm_spec::linalg::{Mat3, Pose, Vec3};
use skyarm_spec::model::JointKind;

fn numbers(values: impl IntoIterator<Item = f64>) -> String {
    values.into_iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(" ")
}

fn matrix(m: &Mat3<f64>) -> String {
    numbers(m.0.iter().flatten().copied())
}

fn pose(p: &Pose<f64>) -> String {
    format!("{} {}", matrix(&p.rot), numbers(p.pos.0))
}

fn main() {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        eprintln!("usage: pinocchio_model SPEC.yaml");
        std::process::exit(2)
    });
    let model = skyarm_spec::load(&path).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    println!("model {} {}", model.name, model.nq());
    println!("gravity {}", numbers(model.gravity.0));
    println!("base {} {} {}", numbers([model.base_mass]), numbers(model.base_com.0), matrix(&model.base_inertia));
    let mut placement = model.mount;
    for joint in &model.joints {
        placement = placement.compose(joint.origin);
        let fixed = joint.after;
        let com: Vec3<f64> = fixed.pos + fixed.rot.mul_vec(joint.com);
        let inertia = fixed.rot.mul_mat(joint.inertia).mul_mat(fixed.rot.transpose());
        let kind = match joint.kind {
            JointKind::Revolute => "RZ",
            JointKind::Prismatic => "PZ",
        };
        println!("joint {kind} {} {} {} {}", pose(&placement), numbers([joint.mass]), numbers(com.0), matrix(&inertia));
        placement = fixed;
    }
    println!("tool {}", pose(&placement.compose(model.tool)));
}
