//! Seeded sampling for tests, benchmarks and the simulator: a SplitMix64 generator
//! (Steele, Lea and Flood 2014; the same numbers on every platform and thread count),
//! random states of a model, and random valid specs that exercise every convention.

use crate::model::{JointKind, Model};

/// SplitMix64: tiny, fast and statistically sound for simulation noise and sampling.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// Standard normal, by Box-Muller.
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
    /// Standard normal truncated to [-bound, bound] by rejection.
    pub fn truncated_gaussian(&mut self, bound: f64) -> f64 {
        loop {
            let x = self.gaussian();
            if x.abs() <= bound {
                return x;
            }
        }
    }
    /// A generator for stream `k`, independent of this one's future draws.
    pub fn fork(&self, k: u64) -> Rng {
        let mut r = Rng(self.0 ^ k.wrapping_mul(0xd1b5_4a32_d192_ed03));
        r.next_u64();
        r
    }
}

/// A random state: base anywhere within `position_range`, roll and pitch within `max_tilt`,
/// any yaw, joints within their limits (a full turn when unlimited; one in four joints
/// exactly at a limit), velocities up to `speed` (rad/s or m/s).
pub fn random_state(model: &Model, rng: &mut Rng, max_tilt: f64, speed: f64) -> (Vec<f64>, Vec<f64>) {
    let mut q = vec![
        rng.range(-2.0, 2.0),
        rng.range(-2.0, 2.0),
        rng.range(0.0, 3.0),
        rng.range(-max_tilt, max_tilt),
        rng.range(-max_tilt, max_tilt),
        rng.range(-3.2, 3.2),
    ];
    for j in &model.joints {
        let [lo, hi] = j.limits.unwrap_or(match j.kind {
            JointKind::Revolute => [-std::f64::consts::PI, std::f64::consts::PI],
            JointKind::Prismatic => [-0.2, 0.2],
        });
        let at_limit = rng.uniform() < 0.25;
        q.push(if at_limit { if rng.uniform() < 0.5 { lo } else { hi } } else { rng.range(lo, hi) });
    }
    let qd = (0..model.nq()).map(|_| rng.range(-speed, speed)).collect();
    (q, qd)
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.6}")).collect();
    format!("[{}]", items.join(", "))
}

/// A random inertia about the CoM that is positive definite and obeys the triangle
/// inequality: a solid box of random size, rotated by small products of inertia.
fn random_inertia(rng: &mut Rng, mass: f64) -> [f64; 6] {
    let (a, b, c) = (rng.range(0.02, 0.3), rng.range(0.02, 0.3), rng.range(0.02, 0.3));
    let k = mass / 12.0;
    let (xx, yy, zz) = (k * (b * b + c * c), k * (a * a + c * c), k * (a * a + b * b));
    let small = 0.05 * xx.min(yy).min(zz);
    [xx, yy, zz, rng.range(-small, small), rng.range(-small, small), rng.range(-small, small)]
}

/// The text of a random valid spec named `name`: `joints` arm joints of random type and
/// DH parameters, a rotated mount and tool, full inertia tensors, and either a phased star
/// or an explicit list of 6 to 8 tilted rotors.
pub fn random_spec_text(rng: &mut Rng, name: &str, joints: usize) -> String {
    let mut s = format!("name: {name}\ngravity: [0.0, 0.0, -9.81]\nbase:\n");
    let base_mass = rng.range(1.0, 3.0);
    s += &format!("  mass: {base_mass:.6}\n  inertia: {}\n", list(&random_inertia(rng, base_mass)));
    s += &random_rotors(rng);
    s += "arm:\n";
    s += &format!(
        "  mount: {{xyz: {}, rpy: {}}}\n",
        list(&[rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(-0.1, 0.0)]),
        list(&[rng.range(-3.0, 3.0), rng.range(-1.5, 1.5), rng.range(-3.0, 3.0)])
    );
    s += &format!(
        "  tool: {{xyz: {}, rpy: {}}}\n",
        list(&[rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(-0.1, 0.1)]),
        list(&[rng.range(-3.0, 3.0), rng.range(-1.5, 1.5), rng.range(-3.0, 3.0)])
    );
    s += if joints == 0 { "  joints: []\n" } else { "  joints:\n" };
    for i in 0..joints {
        let prismatic = rng.uniform() < 0.3;
        let mass = rng.range(0.05, 0.3);
        s += &format!("    - name: j{i}\n      type: {}\n", if prismatic { "prismatic" } else { "revolute" });
        s += &format!(
            "      dh: {{a: {:.6}, alpha: {:.6}, d: {:.6}, theta: {:.6}}}\n",
            rng.range(-0.3, 0.3),
            rng.range(-3.1, 3.1),
            rng.range(-0.2, 0.2),
            rng.range(-3.1, 3.1)
        );
        if prismatic {
            s += "      limits: [-0.1, 0.2]\n";
        } else if rng.uniform() < 0.6 {
            s += "      limits: [-2.0, 2.5]\n";
        }
        s += &format!("      damping: {:.6}\n      mass: {mass:.6}\n", rng.range(0.0, 0.01));
        s += &format!(
            "      com: {}\n      inertia: {}\n",
            list(&[rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(-0.1, 0.1)]),
            list(&random_inertia(rng, mass))
        );
    }
    s
}

/// The models the property tests run on: the shipped specs of `models_dir` (every `*.yaml`,
/// sorted), random DH specs with `dh` joints each and random frame-form robots (rpy origins,
/// oblique axes, fixed joints, massless links, the base's centre of mass off its frame) with
/// `frames` moving joints each, drawn from `seed`.
pub fn test_models(models_dir: &std::path::Path, seed: u64, dh: &[usize], frames: &[usize]) -> Vec<Model> {
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(models_dir)
        .unwrap_or_else(|e| panic!("{}: {e}", models_dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    let mut models: Vec<Model> = files.iter().map(|f| crate::load(f).unwrap_or_else(|e| panic!("{e}"))).collect();
    let mut rng = Rng::new(seed);
    for &joints in dh {
        let text = random_spec_text(&mut rng, &format!("random{joints}"), joints);
        models.push(crate::parse_str(&text, "random").unwrap_or_else(|e| panic!("{e}\n{text}")));
    }
    for &joints in frames {
        let (text, _, _) = random_frame_specs(&mut rng, &format!("frames{joints}"), joints);
        models.push(crate::parse_str(&text, "frames").unwrap_or_else(|e| panic!("{e}\n{text}")));
    }
    models
}

/// The `rotors:` section of a random spec: a phased star or 6 to 8 tilted rotors in a list.
fn random_rotors(rng: &mut Rng) -> String {
    let mut s = String::new();
    s += &format!("rotors:\n  k_f: {:.6e}\n  k_d: {:.6e}\n", rng.range(2e-5, 4e-5), rng.range(3e-7, 7e-7));
    if rng.uniform() < 0.5 {
        s += &format!(
            "  star: {{count: 6, radius: {:.6}, tilt: {:.6}, height: {:.6}, phase: {:.6}}}\n",
            rng.range(0.2, 0.5),
            rng.range(0.2, 0.6),
            rng.range(-0.05, 0.05),
            rng.range(-1.0, 1.0)
        );
    } else {
        let count = 6 + (rng.next_u64() % 3) as usize;
        s += "  list:\n";
        for i in 0..count {
            let beta = i as f64 * std::f64::consts::TAU / count as f64 + rng.range(-0.1, 0.1);
            let r = rng.range(0.25, 0.45);
            let tilt = if i % 2 == 0 { 0.4 } else { -0.4 } + rng.range(-0.1, 0.1);
            let axis = [-tilt.sin() * beta.sin() * 0.9, tilt.sin() * beta.cos(), tilt.cos() * rng.range(0.8, 1.3)];
            let pos = [r * beta.cos(), r * beta.sin(), rng.range(-0.03, 0.03)];
            s += &format!("    - {{position: {}, axis: {}, spin: {}}}\n", list(&pos), list(&axis), if i % 2 == 0 { -1 } else { 1 });
        }
    }
    s
}

/// One joint of a random robot in frame form (URDF's joint and the link after it).
struct FrameDraw {
    kind: &'static str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    limits: Option<[f64; 2]>,
    damping: f64,
    /// The link's `<inertial>`; `None`: a massless link.
    inertial: Option<InertialDraw>,
}

#[derive(Clone, Copy)]
struct InertialDraw {
    xyz: [f64; 3],
    rpy: [f64; 3],
    mass: f64,
    inertia: [f64; 6],
}

struct RobotDraw {
    base_mass: f64,
    base_com: [f64; 3],
    base_inertia: [f64; 6],
    joints: Vec<FrameDraw>,
    tool_xyz: [f64; 3],
    tool_rpy: [f64; 3],
}

fn random_rpy(rng: &mut Rng) -> [f64; 3] {
    [rng.range(-3.1, 3.1), rng.range(-1.5, 1.5), rng.range(-3.1, 3.1)]
}

fn random_xyz(rng: &mut Rng, r: f64) -> [f64; 3] {
    [rng.range(-r, r), rng.range(-r, r), rng.range(-r, r)]
}

/// A random robot in frame form: `moving` joints of every URDF kind that flies (revolute,
/// continuous, prismatic) along coordinate or oblique axes, with rpy origins, fixed joints
/// between them (some with mass of their own, some massless), rotated inertials with
/// products of inertia, a base centre of mass off its frame and a massless tip link.
fn random_frames(rng: &mut Rng, moving: usize) -> RobotDraw {
    let base_mass = rng.range(1.0, 3.0);
    let base_com = random_xyz(rng, 0.03);
    let base_inertia = random_inertia(rng, base_mass);
    let mut joints = Vec::new();
    let mut placed = 0;
    while placed < moving || joints.is_empty() && moving > 0 {
        let fixed = rng.uniform() < 0.25;
        let kind = if fixed {
            "fixed"
        } else {
            placed += 1;
            ["revolute", "revolute", "continuous", "prismatic"][(rng.next_u64() % 4) as usize]
        };
        let axis = match rng.next_u64() % 8 {
            k @ 0..6 => {
                let mut a = [0.0; 3];
                a[(k / 2) as usize] = if k % 2 == 0 { 1.0 } else { -1.0 };
                a
            }
            _ => random_xyz(rng, 1.0),
        };
        let limits = match kind {
            "revolute" => Some([rng.range(-3.0, -0.5), rng.range(0.5, 3.0)]),
            "prismatic" => Some([-0.1, 0.2]),
            _ => None,
        };
        // The last moving link must carry mass (it has nothing after it but the massless tip).
        let massless = rng.uniform() < 0.15 && placed < moving;
        let inertial = (!massless).then(|| {
            let mass = rng.range(0.05, 0.3);
            InertialDraw { xyz: random_xyz(rng, 0.1), rpy: random_rpy(rng), mass, inertia: random_inertia(rng, mass) }
        });
        let (xyz, rpy) = (random_xyz(rng, 0.15), random_rpy(rng));
        joints.push(FrameDraw { kind, xyz, rpy, axis, limits, damping: rng.range(0.0, 0.01), inertial });
    }
    let (tool_xyz, tool_rpy) = (random_xyz(rng, 0.1), random_rpy(rng));
    RobotDraw { base_mass, base_com, base_inertia, joints, tool_xyz, tool_rpy }
}

fn words(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(" ")
}

/// The same random robot twice: a spec whose arm is the joint list in frame form, and a spec
/// with its URDF (the spec refers to `NAME.urdf`), `(yaml_spec, urdf_spec, urdf)`. Both describe
/// one robot, to round-off of the parsers.
pub fn random_frame_specs(rng: &mut Rng, name: &str, moving: usize) -> (String, String, String) {
    let rotors = random_rotors(rng);
    let RobotDraw { base_mass, base_com, base_inertia, joints, tool_xyz, tool_rpy } = random_frames(rng, moving);
    let inertia_attrs = |i: &[f64; 6]| {
        format!(
            "ixx=\"{:.9e}\" ixy=\"{:.9e}\" ixz=\"{:.9e}\" iyy=\"{:.9e}\" iyz=\"{:.9e}\" izz=\"{:.9e}\"",
            i[0], i[3], i[4], i[1], i[5], i[2]
        )
    };
    let exact = |i: &[f64; 6]| i.map(|x| format!("{x:.9e}").parse::<f64>().unwrap_or(x));
    let (base_inertia, joints_inertia): ([f64; 6], Vec<Option<[f64; 6]>>) =
        (exact(&base_inertia), joints.iter().map(|j| j.inertial.map(|i| exact(&i.inertia))).collect());
    let list6 = |v: &[f64; 6]| format!("[{}]", v.iter().map(|x| format!("{x:.9e}")).collect::<Vec<_>>().join(", "));
    // YAML, frame form.
    let mut yaml = format!(
        "name: {name}\ngravity: [0.0, 0.0, -9.81]\nbase:\n  mass: {base_mass:.6}\n  com: {}\n  inertia: {}\n",
        list(&base_com),
        list6(&base_inertia)
    );
    yaml += &rotors;
    yaml += &format!(
        "arm:\n  tool: {{xyz: {}, rpy: {}}}\n  joints:{}\n",
        list(&tool_xyz),
        list(&tool_rpy),
        if joints.is_empty() { " []" } else { "" }
    );
    for (k, j) in joints.iter().enumerate() {
        yaml += &format!("    - name: j{k}\n      type: {}\n      origin: {{xyz: {}, rpy: {}}}\n", j.kind, list(&j.xyz), list(&j.rpy));
        if j.kind != "fixed" {
            yaml += &format!("      axis: {}\n      damping: {:.6}\n", list(&j.axis), j.damping);
        }
        if let (Some(l), true) = (j.limits, j.kind != "fixed") {
            yaml += &format!("      limits: {}\n", list(&l));
        }
        if let (Some(InertialDraw { xyz, rpy, mass, .. }), Some(i)) = (j.inertial, joints_inertia[k]) {
            yaml += &format!(
                "      inertial: {{origin: {{xyz: {}, rpy: {}}}, mass: {mass:.6}, inertia: {}}}\n",
                list(&xyz),
                list(&rpy),
                list6(&i)
            );
        }
    }
    // URDF.
    let mut urdf = format!("<?xml version=\"1.0\"?>\n<robot name=\"{name}\">\n");
    urdf += &format!(
        "  <link name=\"base\">\n    <inertial>\n      <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n      <mass value=\"{base_mass:.6}\"/>\n      <inertia {}/>\n    </inertial>\n    <visual><geometry><box size=\"0.5 0.5 0.1\"/></geometry></visual>\n  </link>\n",
        words(&base_com),
        inertia_attrs(&base_inertia)
    );
    let mut parent = "base".to_string();
    for (k, j) in joints.iter().enumerate() {
        let link = format!("l{k}");
        urdf += &format!("  <link name=\"{link}\">\n");
        if let (Some(InertialDraw { xyz, rpy, mass, .. }), Some(i)) = (j.inertial, joints_inertia[k]) {
            urdf += &format!(
                "    <inertial>\n      <origin xyz=\"{}\" rpy=\"{}\"/>\n      <mass value=\"{mass:.6}\"/>\n      <inertia {}/>\n    </inertial>\n",
                words(&xyz),
                words(&rpy),
                inertia_attrs(&i)
            );
        }
        urdf += "  </link>\n";
        urdf += &format!(
            "  <joint name=\"j{k}\" type=\"{}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{link}\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/>\n",
            j.kind,
            words(&j.xyz),
            words(&j.rpy)
        );
        if j.kind != "fixed" {
            urdf += &format!("    <axis xyz=\"{}\"/>\n    <dynamics damping=\"{:.6}\" friction=\"0\"/>\n", words(&j.axis), j.damping);
        }
        if let (Some([lo, hi]), true) = (j.limits, j.kind != "fixed") {
            urdf += &format!("    <limit lower=\"{lo:.6}\" upper=\"{hi:.6}\" effort=\"1\" velocity=\"1\"/>\n");
        }
        urdf += "  </joint>\n";
        parent = link;
    }
    urdf += &format!(
        "  <link name=\"tip\"/>\n  <joint name=\"tip_frame\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    <child link=\"tip\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/>\n  </joint>\n</robot>\n",
        words(&tool_xyz),
        words(&tool_rpy)
    );
    let urdf_spec =
        format!("name: {name}\ngravity: [0.0, 0.0, -9.81]\nurdf:\n  file: {name}.urdf\n  base_link: base\n  tip_link: tip\n{rotors}");
    (yaml, urdf_spec, urdf)
}
