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
    pub base: Spanned<RawBase>,
    pub rotors: Spanned<RawRotors>,
    pub arm: Option<Spanned<RawArm>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBase {
    pub mass: Num,
    pub inertia: Vector,
    pub damping: Option<Vector>,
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
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawJoint {
    pub name: Spanned<String>,
    #[serde(rename = "type")]
    pub kind: Spanned<RawJointType>,
    pub dh: Spanned<RawDh>,
    pub limits: Option<Vector>,
    pub damping: Option<Num>,
    pub mass: Num,
    pub com: Vector,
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
