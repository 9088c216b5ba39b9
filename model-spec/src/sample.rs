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
