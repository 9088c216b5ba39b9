//! `skyarm check FILE`: validate a spec and summarise what it describes, including whether
//! the platform can hover within its rotor bounds.

use skyarm_spec::Model;

/// A human-readable summary of a valid model.
pub fn summary(model: &Model) -> String {
    let mut out = String::new();
    let nu = model.nu();
    let push = |out: &mut String, s: String| {
        out.push_str(&s);
        out.push('\n');
    };
    push(&mut out, format!("model {} ({}), spec hash {:016x}", model.name, model.source, model.hash));
    push(&mut out, format!("  degrees of freedom: {} (6 base + {} arm joints), rotors: {nu}", model.nq(), model.joints.len()));
    push(&mut out, format!("  total mass: {:.4} kg", model.total_mass()));
    let c = model.base_com.0;
    push(
        &mut out,
        format!(
            "  base: {:.4} kg, centre of mass [{:.4}, {:.4}, {:.4}] m in R (q[0..3] places R's origin)",
            model.base_mass, c[0], c[1], c[2]
        ),
    );
    if let Some(urdf) = &model.urdf {
        push(&mut out, format!("  from URDF {}", urdf.file));
        if !urdf.held.is_empty() {
            push(&mut out, format!("  URDF joints off the chain, held at zero: {}", urdf.held.join(", ")));
        }
    }
    push(
        &mut out,
        format!(
            "  derivative kernels: {}",
            if model.derivative_kernels { "yes (kernels: {derivatives: true})" } else { "no (add kernels: {derivatives: true} for MPC)" }
        ),
    );
    for (i, j) in model.joints.iter().enumerate() {
        let limits = j.limits.map_or("unlimited".to_string(), |[lo, hi]| format!("[{lo}, {hi}]"));
        push(&mut out, format!("  joint {} {:?} {:?}, limits {limits}", i + 1, j.name, j.kind));
    }
    // At the level, arm-straight state q = 0.
    let hover = hover_inputs(model, &vec![0.0; model.nq()]);
    let sv = skyarm_spec::allocation_singular_values(model);
    push(&mut out, format!("  condition number of G_w(0): {:.3}", sv[5] / sv[0]));
    match hover {
        Some((u, clamped)) => {
            let speeds: Vec<String> = u.iter().map(|x| format!("{:.1}", x.max(0.0).sqrt())).collect();
            let inputs: Vec<String> = u.iter().map(|x| format!("{x:.4e}")).collect();
            let fits = clamped == 0;
            push(&mut out, format!("  hover inputs u [(rad/s)^2]: [{}]", inputs.join(", ")));
            push(&mut out, format!("  hover rotor speeds [rad/s]: [{}]", speeds.join(", ")));
            push(
                &mut out,
                format!("  hover within rotor bounds [{:e}, {:e}]: {}", model.u_min, model.u_max, if fits { "yes" } else { "NO" }),
            );
        }
        None => push(&mut out, "  hover inputs: G_w is singular at level hover".into()),
    }
    let theta = tilt_envelope(model);
    push(
        &mut out,
        format!("  tilt envelope: {theta:.4} rad ({:.1} deg), the largest tilt at which the rotors hold the weight", theta.to_degrees()),
    );
    out
}

pub use skyarm_sim::hover::hover_inputs;

/// `skyarm_controller::tilt_envelope` of a spec loaded at run time (each rotor's own thrust
/// and drag factors are 1 in a spec).
pub fn tilt_envelope(model: &Model) -> f64 {
    let positions: Vec<[f64; 3]> = model.rotors.iter().map(|r| r.position.0).collect();
    let axes: Vec<[f64; 3]> = model.rotors.iter().map(|r| r.axis.0).collect();
    let spins: Vec<f64> = model.rotors.iter().map(|r| r.spin).collect();
    let g = model.gravity.0;
    skyarm_controller::tilt_envelope::envelope(&skyarm_controller::tilt_envelope::Rotors {
        positions: &positions,
        axes: &axes,
        spins: &spins,
        k_f: model.k_f,
        k_d: model.k_d,
        u_min: model.u_min,
        u_max: model.u_max,
        weight: model.total_mass() * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt(),
    })
}
