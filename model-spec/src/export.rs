//! A model written back out as a URDF and a spec that refers to it: the way any skyarm model
//! (a DH table, say) goes to the URDF tools (RViz, Pinocchio, Drake), and the tests' way of
//! writing each DH arm as URDF. URDF link i is the moved joint frame `origin * Z(q)` of
//! joint i (docs/spec.md, "Joint frames"), so the model's `after` becomes the placement of
//! link i's inertia and of the next joint; the tool is a massless link `tool` on a fixed joint.
//! Numbers are written in Rust's shortest round-trip form: reading the file back gives the
//! same `f64`s.

use crate::linalg::{Mat3, Pose};
use crate::model::{JointKind, Model};

/// `[r, p, y]` of a rotation `Rz(y) Ry(p) Rx(r)` (docs/spec.md's rpy).
pub fn rpy_of(r: &Mat3<f64>) -> [f64; 3] {
    let m = r.0;
    let pitch = (-m[2][0]).clamp(-1.0, 1.0).asin();
    if m[2][0].abs() < 1.0 - 1e-12 {
        [m[2][1].atan2(m[2][2]), pitch, m[1][0].atan2(m[0][0])]
    } else {
        // Gimbal lock: only roll - yaw (or roll + yaw) is defined; put it all in yaw.
        [0.0, pitch, (-m[0][1]).atan2(m[1][1])]
    }
}

fn words(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(" ")
}

/// `<origin xyz=.. rpy=../>` of a placement.
pub fn origin(p: &Pose<f64>) -> String {
    format!("<origin xyz=\"{}\" rpy=\"{}\"/>", words(&p.pos.0), words(&rpy_of(&p.rot)))
}

/// `<inertial>` of a body with centre of mass `com` and inertia `inertia` (about it, in the
/// axes of `frame`), placed in the link by `frame`.
fn inertial(mass: f64, frame: &Pose<f64>, inertia: &Mat3<f64>) -> String {
    let i = inertia.0;
    format!(
        "    <inertial>\n      {}\n      <mass value=\"{mass:?}\"/>\n      <inertia ixx=\"{:?}\" ixy=\"{:?}\" ixz=\"{:?}\" iyy=\"{:?}\" iyz=\"{:?}\" izz=\"{:?}\"/>\n    </inertial>\n",
        origin(frame),
        i[0][0],
        i[0][1],
        i[0][2],
        i[1][1],
        i[1][2],
        i[2][2]
    )
}

/// The model as a URDF: `base_link`, one link per joint (`link1` ..), and `tool`.
pub fn urdf_of(model: &Model) -> String {
    let mut s = format!("<?xml version=\"1.0\"?>\n<!-- {} written as URDF by skyarm -->\n<robot name=\"{}\">\n", model.name, model.name);
    let base_frame = Pose { rot: Mat3::identity(), pos: model.base_com };
    s += &format!("  <link name=\"base_link\">\n{}  </link>\n", inertial(model.base_mass, &base_frame, &model.base_inertia));
    let mut parent = "base_link".to_string();
    // The placement of the next joint in the current URDF link.
    let mut next = model.mount;
    for (i, j) in model.joints.iter().enumerate() {
        let link = format!("link{}", i + 1);
        let kind = match (j.kind, j.limits) {
            (JointKind::Prismatic, _) => "prismatic",
            (JointKind::Revolute, Some(_)) => "revolute",
            (JointKind::Revolute, None) => "continuous",
        };
        let body_frame = Pose { rot: j.after.rot, pos: j.after.apply(j.com) };
        s += &format!("  <link name=\"{link}\">\n{}  </link>\n", inertial(j.mass, &body_frame, &j.inertia));
        // An unlimited prismatic joint has no <limit> (URDF wants one; skyarm reads none as
        // unlimited, as it does for a continuous joint).
        let limit = match j.limits {
            Some([lo, hi]) => format!("    <limit lower=\"{lo:?}\" upper=\"{hi:?}\" effort=\"0\" velocity=\"0\"/>\n"),
            None => String::new(),
        };
        s += &format!(
            "  <joint name=\"{}\" type=\"{kind}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{link}\"/>\n    {}\n    <axis xyz=\"0 0 1\"/>\n{limit}    <dynamics damping=\"{:?}\"/>\n  </joint>\n",
            j.name,
            origin(&next.compose(j.origin)),
            j.damping
        );
        parent = link;
        next = j.after;
    }
    s += "  <link name=\"tool\"/>\n";
    s += &format!(
        "  <joint name=\"tool_frame\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    <child link=\"tool\"/>\n    {}\n  </joint>\n</robot>\n",
        origin(&next.compose(model.tool))
    );
    s
}

/// A spec flying `urdf_file` (the output of [`urdf_of`] for `model`) with `model`'s rotors,
/// gravity and base damping, named `name`.
pub fn spec_with_urdf(model: &Model, name: &str, urdf_file: &str) -> String {
    let list = |v: &[f64]| format!("[{}]", v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", "));
    let mut s = format!("name: {name}\ngravity: {}\n", list(&model.gravity.0));
    s += &format!("base:\n  damping: {}\n", list(&model.base_damping));
    s += &format!("urdf:\n  file: {urdf_file}\n  base_link: base_link\n  tip_link: tool\n");
    s += &format!("rotors:\n  k_f: {:?}\n  k_d: {:?}\n  u_min: {:?}\n", model.k_f, model.k_d, model.u_min);
    if model.u_max.is_finite() {
        s += &format!("  u_max: {:?}\n", model.u_max);
    }
    s += "  list:\n";
    for r in &model.rotors {
        s += &format!("    - {{position: {}, axis: {}, spin: {:?}}}\n", list(&r.position.0), list(&r.axis.0), r.spin);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_round_trips() {
        for rpy in [[0.3, -0.7, 2.9], [-3.0, 1.2, -0.4], [0.0, 0.0, 0.0], [1.0, std::f64::consts::FRAC_PI_2, 0.5]] {
            let r = Mat3::from_rpy(rpy);
            let back = Mat3::from_rpy(rpy_of(&r));
            for k in 0..3 {
                assert!((back.column(k) - r.column(k)).norm() < 1e-15, "{rpy:?}");
            }
        }
    }
}
