//! The YAML file exactly as written (docs/spec.md, "The file"): every leaf keeps its source
//! location so that validation can point at the line and column of a bad value.
//! Unknown fields are refused by serde itself.

use serde::Deserialize;
use serde_saphyr::Spanned;

pub type Num = Spanned<f64>;
pub type Vector = Spanned<Vec<Num>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSpec {
    pub name: Spanned<String>,
    pub gravity: Option<Vector>,
    /// Required unless `urdf` describes the base (then it overrides what it gives).
    pub base: Option<Spanned<RawBase>>,
    pub rotors: Spanned<RawRotors>,
    pub arm: Option<Spanned<RawArm>>,
    pub urdf: Option<Spanned<RawUrdf>>,
    pub kernels: Option<Spanned<RawKernels>>,
}

/// `kernels: {derivatives: true}`: the kernel families a spec opts into (docs/spec.md,
/// "Kernels").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawKernels {
    pub derivatives: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBase {
    pub mass: Option<Num>,
    pub inertia: Option<Vector>,
    pub com: Option<Vector>,
    pub damping: Option<Vector>,
}

/// `urdf: {file, base_link, tip_link, tool}` (docs/spec.md, "From a URDF").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawUrdf {
    pub file: Spanned<String>,
    pub base_link: Spanned<String>,
    pub tip_link: Spanned<String>,
    pub tool: Option<Spanned<RawPose>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRotors {
    pub k_f: Num,
    pub k_d: Num,
    pub u_min: Option<Num>,
    pub u_max: Option<Num>,
    pub star: Option<Spanned<RawStar>>,
    pub list: Option<Spanned<Vec<Spanned<RawRotor>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStar {
    pub count: Num,
    pub radius: Num,
    pub tilt: Num,
    pub height: Option<Num>,
    pub phase: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRotor {
    pub position: Vector,
    pub axis: Vector,
    pub spin: Num,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawArm {
    pub mount: Option<Spanned<RawPose>>,
    pub tool: Option<Spanned<RawPose>>,
    #[serde(default)]
    pub joints: Vec<Spanned<RawJoint>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPose {
    pub xyz: Option<Vector>,
    pub rpy: Option<Vector>,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RawJointType {
    Revolute,
    Prismatic,
    /// Revolute without limits.
    Continuous,
    /// Merged into the link before it.
    Fixed,
}

/// A joint in DH form (`dh`, `mass`, `com`, `inertia`) or in URDF form (`origin`, `axis`,
/// `inertial`); docs/spec.md says which fields go with which.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawJoint {
    pub name: Spanned<String>,
    #[serde(rename = "type")]
    pub kind: Spanned<RawJointType>,
    pub dh: Option<Spanned<RawDh>>,
    pub origin: Option<Spanned<RawPose>>,
    pub axis: Option<Vector>,
    pub limits: Option<Vector>,
    pub damping: Option<Num>,
    pub mass: Option<Num>,
    pub com: Option<Vector>,
    pub inertia: Option<Vector>,
    pub inertial: Option<Spanned<RawInertial>>,
}

/// URDF's `<inertial>`: the centre of mass and principal axes (`origin`) in the link frame,
/// the mass, the inertia about the centre of mass in the `origin`'s axes.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInertial {
    pub origin: Option<Spanned<RawPose>>,
    pub mass: Num,
    pub inertia: Vector,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDh {
    pub a: Num,
    pub alpha: Num,
    pub d: Num,
    pub theta: Num,
}
