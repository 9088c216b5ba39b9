//! Writes random valid specs (prismatic joints, rotated mount and tool, full inertia
//! tensors, phased stars or explicit lists of 6 to 8 rotors) into a directory, for
//! `SKYARM_MODELS=DIR cargo test`: the generator is checked on models nobody tuned it to.
//! Every other spec beyond COUNT / 2 is a robot from a URDF written beside it (rpy origins,
//! oblique axes, fixed joints, massless links, the base's centre of mass off its frame).
//! Every other DH spec, and every other URDF one, asks for the derivative kernels
//! (`kernels: {derivatives: true}`), which tests/tests/derivatives.rs then checks.
//!
//! Usage: `cargo run -p skyarm-tests --example random_specs -- DIR [COUNT] [SEED]`

use skyarm_spec::sample::{Rng, random_frame_specs, random_spec_text};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(dir) = args.get(1) else {
        eprintln!("usage: random_specs DIR [COUNT] [SEED]");
        std::process::exit(2);
    };
    let count: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(4);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{dir}: {e}"));
    let mut rng = Rng::new(seed);
    let write = |path: String, text: &str| {
        std::fs::write(&path, text).unwrap_or_else(|e| panic!("{path}: {e}"));
        println!("{path}");
    };
    const DERIVATIVES: &str = "kernels:\n  derivatives: true\n";
    for i in 0..count {
        let joints = i % 6;
        let name = format!("random_{seed}_{i}");
        if i >= count / 2 && i % 2 == 1 {
            let (_, mut spec, urdf) = random_frame_specs(&mut rng, &name, joints + 1);
            if i % 4 == 3 {
                spec += DERIVATIVES;
            }
            write(format!("{dir}/{name}.urdf"), &urdf);
            let path = format!("{dir}/{name}.yaml");
            skyarm_spec::parse_str(&spec, &path).unwrap_or_else(|e| panic!("generated an invalid spec: {e}"));
            write(path, &spec);
            continue;
        }
        let mut text = random_spec_text(&mut rng, &name, joints);
        if i % 2 == 0 {
            text += DERIVATIVES;
        }
        skyarm_spec::parse_str(&text, &name).unwrap_or_else(|e| panic!("generated an invalid spec: {e}"));
        write(format!("{dir}/{name}.yaml"), &text);
    }
}
