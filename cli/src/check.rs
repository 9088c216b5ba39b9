//! `skyarm check FILE`: validate a spec and summarise what it describes, including whether
//! the platform can hover within its rotor bounds.

use skyarm_spec::Model;

/// What `skyarm check` says of a valid model (also `skyarm.check` in Python, as a dict).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Facts {
    pub name: String,
    pub source: String,
    pub spec_hash: String,
    pub nq: usize,
    pub nu: usize,
    pub joints: Vec<JointFacts>,
    /// kg
    pub total_mass: f64,
    pub base_mass: f64,
    /// m in R
    pub base_com: [f64; 3],
    /// The URDF the spec refers to, and its joints off the chain (held at zero).
    pub urdf: Option<String>,
    pub urdf_held: Vec<String>,
    pub derivative_kernels: bool,
    /// `sigma_max / sigma_min` of `G_w(0)`.
    pub allocation_condition: f64,
    /// At level hover with the arm straight (`q = 0`): the inputs `u` ((rad/s)^2), the
    /// speeds (rad/s) and whether they fit the bounds; `None` when `G_w` is singular there.
    pub hover_inputs: Option<Vec<f64>>,
    pub hover_speeds: Option<Vec<f64>>,
    pub hover_within_bounds: Option<bool>,
    pub u_min: f64,
    pub u_max: f64,
    /// rad: the largest tilt at which the rotors hold the weight.
    pub tilt_envelope: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct JointFacts {
    pub name: String,
    pub kind: String,
    pub limits: Option<[f64; 2]>,
}

/// The facts of a valid model.
pub fn facts(model: &Model) -> Facts {
    let hover = hover_inputs(model, &vec![0.0; model.nq()]);
    let sv = skyarm_spec::allocation_singular_values(model);
    Facts {
        name: model.name.clone(),
        source: model.source.clone(),
        spec_hash: format!("{:016x}", model.hash),
        nq: model.nq(),
        nu: model.nu(),
        joints: model.joints.iter().map(|j| JointFacts { name: j.name.clone(), kind: format!("{:?}", j.kind), limits: j.limits }).collect(),
        total_mass: model.total_mass(),
        base_mass: model.base_mass,
        base_com: model.base_com.0,
        urdf: model.urdf.as_ref().map(|u| u.file.clone()),
        urdf_held: model.urdf.as_ref().map_or(Vec::new(), |u| u.held.clone()),
        derivative_kernels: model.derivative_kernels,
        allocation_condition: sv[5] / sv[0],
        hover_speeds: hover.as_ref().map(|(u, _)| u.iter().map(|x| x.max(0.0).sqrt()).collect()),
        hover_within_bounds: hover.as_ref().map(|(_, clamped)| *clamped == 0),
        hover_inputs: hover.map(|(u, _)| u),
        u_min: model.u_min,
        u_max: model.u_max,
        tilt_envelope: tilt_envelope(model),
    }
}

/// A human-readable summary of a valid model.
pub fn summary(model: &Model) -> String {
    let f = facts(model);
    let mut out = String::new();
    let push = |out: &mut String, s: String| {
        out.push_str(&s);
        out.push('\n');
    };
    push(&mut out, format!("model {} ({}), spec hash {}", f.name, f.source, f.spec_hash));
    push(&mut out, format!("  degrees of freedom: {} (6 base + {} arm joints), rotors: {}", f.nq, f.joints.len(), f.nu));
    push(&mut out, format!("  total mass: {:.4} kg", f.total_mass));
    let c = f.base_com;
    push(
        &mut out,
        format!("  base: {:.4} kg, centre of mass [{:.4}, {:.4}, {:.4}] m in R (q[0..3] places R's origin)", f.base_mass, c[0], c[1], c[2]),
    );
    if let Some(urdf) = &f.urdf {
        push(&mut out, format!("  from URDF {urdf}"));
        if !f.urdf_held.is_empty() {
            push(&mut out, format!("  URDF joints off the chain, held at zero: {}", f.urdf_held.join(", ")));
        }
    }
    push(
        &mut out,
        format!(
            "  derivative kernels: {}",
            if f.derivative_kernels { "yes (kernels: {derivatives: true})" } else { "no (add kernels: {derivatives: true} for MPC)" }
        ),
    );
    for (i, j) in f.joints.iter().enumerate() {
        let limits = j.limits.map_or("unlimited".to_string(), |[lo, hi]| format!("[{lo}, {hi}]"));
        push(&mut out, format!("  joint {} {:?} {}, limits {limits}", i + 1, j.name, j.kind));
    }
    push(&mut out, format!("  condition number of G_w(0): {:.3}", f.allocation_condition));
    match (&f.hover_inputs, &f.hover_speeds, f.hover_within_bounds) {
        (Some(u), Some(speeds), Some(fits)) => {
            let speeds: Vec<String> = speeds.iter().map(|x| format!("{x:.1}")).collect();
            let inputs: Vec<String> = u.iter().map(|x| format!("{x:.4e}")).collect();
            push(&mut out, format!("  hover inputs u [(rad/s)^2]: [{}]", inputs.join(", ")));
            push(&mut out, format!("  hover rotor speeds [rad/s]: [{}]", speeds.join(", ")));
            push(&mut out, format!("  hover within rotor bounds [{:e}, {:e}]: {}", f.u_min, f.u_max, if fits { "yes" } else { "NO" }));
        }
        _ => push(&mut out, "  hover inputs: G_w is singular at level hover".into()),
    }
    let theta = f.tilt_envelope;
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
