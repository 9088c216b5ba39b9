//! The run for other viewers (RViz, Meshcat, Foxglove): the model as URDF and the motion as a
//! joint-state CSV. URDF has no floating joint skyarm reads, so the base's pose is columns of
//! its own (position and the unit quaternion `w x y z` of R in W); the arm's joints are named
//! as in the URDF; the rotors hang off `base_link` on fixed joints with their thrust axis as the
//! link's z (`skyarm_spec::export::urdf_of` writes the rest).

use std::fmt::Write as _;
use std::path::Path;

use skyarm_spec::Model;
use skyarm_spec::linalg::{Mat3, Pose};

use crate::Recording;

/// Writes `dir/<model>.urdf` and `dir/joint_states.csv`; returns the two paths.
pub fn write_urdf(model: &Model, rec: &Recording, dir: &Path) -> Result<[std::path::PathBuf; 2], String> {
    rec.check_model(model)?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let urdf = dir.join(format!("{}.urdf", model.name));
    std::fs::write(&urdf, urdf_with_rotors(model)).map_err(|e| format!("{}: {e}", urdf.display()))?;
    let states = dir.join("joint_states.csv");
    std::fs::write(&states, joint_states(model, rec)?).map_err(|e| format!("{}: {e}", states.display()))?;
    Ok([urdf, states])
}

/// `urdf_of` with one massless link per rotor on a fixed joint.
fn urdf_with_rotors(model: &Model) -> String {
    let mut s = skyarm_spec::export::urdf_of(model);
    let end = s.rfind("</robot>").expect("urdf_of closes the robot");
    let mut rotors = String::new();
    for (k, r) in model.rotors.iter().enumerate() {
        let frame = Pose { rot: skyarm_spec::model::axis_frame(r.axis), pos: r.position };
        let _ = write!(
            rotors,
            "  <link name=\"rotor{n}\"/>\n  <joint name=\"rotor{n}_mount\" type=\"fixed\">\n    <parent link=\"base_link\"/>\n    <child link=\"rotor{n}\"/>\n    {}\n  </joint>\n",
            skyarm_spec::export::origin(&frame),
            n = k + 1
        );
    }
    s.insert_str(end, &rotors);
    s
}

/// `[w, x, y, z]` of a rotation (Shepperd's method: the largest of the four first).
fn quaternion(r: &Mat3<f64>) -> [f64; 4] {
    let m = r.0;
    let trace = m[0][0] + m[1][1] + m[2][2];
    let q = if trace > m[0][0].max(m[1][1]).max(m[2][2]) {
        let w = (1.0 + trace).sqrt() / 2.0;
        [w, (m[2][1] - m[1][2]) / (4.0 * w), (m[0][2] - m[2][0]) / (4.0 * w), (m[1][0] - m[0][1]) / (4.0 * w)]
    } else if m[0][0] >= m[1][1] && m[0][0] >= m[2][2] {
        let x = (1.0 + 2.0 * m[0][0] - trace).sqrt() / 2.0;
        [(m[2][1] - m[1][2]) / (4.0 * x), x, (m[0][1] + m[1][0]) / (4.0 * x), (m[0][2] + m[2][0]) / (4.0 * x)]
    } else if m[1][1] >= m[2][2] {
        let y = (1.0 + 2.0 * m[1][1] - trace).sqrt() / 2.0;
        [(m[0][2] - m[2][0]) / (4.0 * y), (m[0][1] + m[1][0]) / (4.0 * y), y, (m[1][2] + m[2][1]) / (4.0 * y)]
    } else {
        let z = (1.0 + 2.0 * m[2][2] - trace).sqrt() / 2.0;
        [(m[1][0] - m[0][1]) / (4.0 * z), (m[0][2] + m[2][0]) / (4.0 * z), (m[1][2] + m[2][1]) / (4.0 * z), z]
    };
    // One hemisphere (w >= 0), so that consecutive rows do not flip sign.
    if q[0] < 0.0 { q.map(|c| -c) } else { q }
}

/// `t, base_x, base_y, base_z, base_qw, base_qx, base_qy, base_qz`, then each arm joint by
/// its URDF name, one row per recorded sample.
fn joint_states(model: &Model, rec: &Recording) -> Result<String, String> {
    let t = &rec.table;
    let q_cols = t.coordinates(model.nq())?;
    let time = t.column("t")?;
    let mut out = String::from("t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz");
    for j in &model.joints {
        let _ = write!(out, ",{}", j.name);
    }
    out.push('\n');
    for row in &t.rows {
        let q: Vec<f64> = q_cols.iter().map(|&c| row[c]).collect();
        let rot = Mat3::from_rpy([q[3], q[4], q[5]]);
        let _ = write!(out, "{}", row[time]);
        for v in q[..3].iter().chain(&quaternion(&rot)).chain(&q[6..]) {
            let _ = write!(out, ",{v:?}");
        }
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quaternion turns vectors as the matrix does, to round-off, across the four
    /// branches of Shepperd's method (near-identity, and half turns about x, y and z).
    #[test]
    fn quaternion_matches_the_rotation() {
        let angles = [[0.1, -0.2, 0.3], [3.1, 0.05, -0.02], [0.02, 3.1, 0.1], [0.03, -0.1, 3.12], [1.0, 1.2, -2.0]];
        for rpy in angles {
            let r = Mat3::from_rpy(rpy);
            let [w, x, y, z] = quaternion(&r);
            assert!(((w * w + x * x + y * y + z * z) - 1.0).abs() < 1e-15, "{rpy:?}");
            // R(q) from the quaternion, against R.
            let rq = [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
            ];
            for (i, row) in rq.iter().enumerate() {
                for (k, x) in row.iter().enumerate() {
                    assert!((x - r.0[i][k]).abs() < 1e-15, "{rpy:?} [{i}][{k}]");
                }
            }
        }
    }
}
