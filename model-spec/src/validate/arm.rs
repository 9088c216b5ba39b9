//! The arm of a spec: its joints (DH rows or joint frames) and links, or the chain of a
//! URDF it refers to, into one joint form (`assemble`).

use serde_saphyr::Spanned;

use super::{Checker, Files};
use crate::assemble::{self, Assembled, Body, FrameJoint};
use crate::linalg::{Pose, Vec3};
use crate::model::{Dh, JointKind, UrdfSource, joint_frames};
use crate::raw::*;

/// A joint's frames (`origin * Z(q) * after`), its DH row if it was one, the link after it.
struct Geometry {
    origin: Pose<f64>,
    after: Pose<f64>,
    dh: Option<Dh>,
    body: Body,
}

impl Checker<'_> {
    /// The base and arm of a `urdf:` spec: the URDF's text, then the chain between its links.
    pub(super) fn urdf_arm(&mut self, u: &RawUrdf, files: &Files) -> Option<(Assembled, UrdfSource)> {
        let (text, file) = match files.read(&u.file.value, self.file) {
            Ok(read) => read,
            Err(message) => {
                self.error_at(u.file.referenced, "urdf.file", message);
                return None;
            }
        };
        let urdf = match crate::urdf::parse(&text, &file) {
            Ok(urdf) => urdf,
            Err(errors) => {
                self.errors.extend(errors);
                return None;
            }
        };
        let mut link = |name: &Spanned<String>, field: &str| {
            let found = urdf.link(&name.value);
            if found.is_none() {
                let some: Vec<&str> = urdf.links.iter().take(8).map(|l| l.name.as_str()).collect();
                self.error_at(
                    name.referenced,
                    field,
                    format!("{file} has no link named {:?} (its links: {})", name.value, some.join(", ")),
                );
            }
            found
        };
        let (base, tip) = (link(&u.base_link, "urdf.base_link"), link(&u.tip_link, "urdf.tip_link"));
        let chain = match urdf.chain(base?, tip?) {
            Ok(chain) => chain,
            Err(message) => {
                self.error_at(u.tip_link.referenced, "urdf.tip_link", format!("{message} in {file}"));
                return None;
            }
        };
        let tool = self.pose(&u.tool, "urdf.tool");
        let source = UrdfSource { path: u.file.value.clone(), file, text, held: chain.held };
        Some((assemble::assemble(chain.base, Pose::identity(), chain.joints, tool), source))
    }
    pub(super) fn arm(&mut self, arm: &RawArm, base: Body) -> Option<Assembled> {
        let mount = self.pose(&arm.mount, "arm.mount");
        let tool = self.pose(&arm.tool, "arm.tool");
        let mut joints = Vec::new();
        let mut ok = true;
        for (i, j) in arm.joints.iter().enumerate() {
            let field = format!("arm.joints[{i}]");
            self.name(&j.value.name, &format!("{field}.name"), true);
            if arm.joints[..i].iter().any(|o| o.value.name.value == j.value.name.value) {
                self.error_at(j.value.name.referenced, &format!("{field}.name"), format!("duplicate joint name {:?}", j.value.name.value));
            }
            match self.joint(&j.value, &field) {
                Some(joint) => joints.push(joint),
                None => ok = false,
            }
        }
        ok.then(|| assemble::assemble(base, mount, joints, tool))
    }
    fn joint(&mut self, j: &RawJoint, field: &str) -> Option<FrameJoint> {
        let f = |k: &str| format!("{field}.{k}");
        let limits = match &j.limits {
            Some(l) => {
                let lim = self.array::<2>(l, &f("limits"))?;
                if lim[0] >= lim[1] {
                    self.error_at(
                        l.referenced,
                        &f("limits"),
                        format!("limits must be [lower, upper] with lower < upper, got [{}, {}]", lim[0], lim[1]),
                    );
                }
                Some(lim)
            }
            None => None,
        };
        let damping = j.damping.as_ref().map_or(0.0, |d| self.non_negative(d, &f("damping")));
        let kind = match j.kind.value {
            RawJointType::Revolute | RawJointType::Continuous => Some(JointKind::Revolute),
            RawJointType::Prismatic => Some(JointKind::Prismatic),
            RawJointType::Fixed => None,
        };
        let limits = if j.kind.value == RawJointType::Continuous { None } else { limits };
        let Geometry { origin, after, dh, body } = match &j.dh {
            Some(dh) => self.dh_joint(j, &dh.value, field)?,
            None => self.frame_joint(j, kind.is_some(), field)?,
        };
        Some(FrameJoint { name: j.name.value.clone(), kind, origin, after, dh, limits, damping, body })
    }
    /// `dh`, `mass`, `com`, `inertia` (docs/spec.md, "Denavit-Hartenberg").
    fn dh_joint(&mut self, j: &RawJoint, dh: &RawDh, field: &str) -> Option<Geometry> {
        let f = |k: &str| format!("{field}.{k}");
        for (given, name) in [
            (j.origin.as_ref().map(|o| o.referenced), "origin"),
            (j.axis.as_ref().map(|a| a.referenced), "axis"),
            (j.inertial.as_ref().map(|i| i.referenced), "inertial"),
        ] {
            if let Some(at) = given {
                self.error_at(
                    at,
                    &f(name),
                    format!("`{name}` belongs to the URDF form of a joint; a joint with `dh` takes `mass`, `com` and `inertia`"),
                );
            }
        }
        let dh = Dh {
            a: self.num(&dh.a, &f("dh.a")),
            alpha: self.num(&dh.alpha, &f("dh.alpha")),
            d: self.num(&dh.d, &f("dh.d")),
            theta: self.num(&dh.theta, &f("dh.theta")),
        };
        let (Some(mass), Some(com), Some(inertia)) = (&j.mass, &j.com, &j.inertia) else {
            let missing = if j.mass.is_none() {
                "mass"
            } else if j.com.is_none() {
                "com"
            } else {
                "inertia"
            };
            self.error_at(
                j.name.referenced,
                field,
                format!("missing field `{missing}` (a joint with `dh` takes `mass`, `com` and `inertia`)"),
            );
            return None;
        };
        let mass = self.positive(mass, &f("mass"));
        let com = self.array::<3>(com, &f("com"));
        let inertia = self.inertia(inertia, &f("inertia"), false);
        Some(Geometry {
            origin: Pose::identity(),
            after: dh.transform(),
            dh: Some(dh),
            body: Body { mass, com: Vec3(com?), inertia: inertia? },
        })
    }
    /// `origin`, `axis`, `inertial` (docs/spec.md, "Joint frames"): `origin * Q`, `Q^T`.
    fn frame_joint(&mut self, j: &RawJoint, moves: bool, field: &str) -> Option<Geometry> {
        let f = |k: &str| format!("{field}.{k}");
        for (given, name) in [
            (j.mass.as_ref().map(|m| m.referenced), "mass"),
            (j.com.as_ref().map(|c| c.referenced), "com"),
            (j.inertia.as_ref().map(|i| i.referenced), "inertia"),
        ] {
            if let Some(at) = given {
                self.error_at(at, &f(name), format!("`{name}` belongs to a joint with `dh`; in the URDF form the link's mass goes in `inertial: {{origin, mass, inertia}}`"));
            }
        }
        let origin = self.pose(&j.origin, &f("origin"));
        let axis = match (&j.axis, moves) {
            (Some(a), true) => {
                let Some(axis) = Vec3(self.array::<3>(a, &f("axis"))?).direction() else {
                    self.error_at(a.referenced, &f("axis"), "joint axis must not be zero".into());
                    return None;
                };
                Some(axis)
            }
            (None, true) => {
                self.error_at(
                    j.name.referenced,
                    field,
                    "missing field `axis` (the joint's axis in its frame, e.g. [0, 0, 1]), or give `dh`".into(),
                );
                return None;
            }
            (_, false) => None,
        };
        let body = match &j.inertial {
            Some(i) => self.inertial(&i.value, &f("inertial"))?,
            None => Body::NONE,
        };
        let (origin, after) = joint_frames(origin, axis);
        Some(Geometry { origin, after, dh: None, body })
    }
    fn inertial(&mut self, i: &RawInertial, field: &str) -> Option<Body> {
        let frame = self.pose(&i.origin, &format!("{field}.origin"));
        let mass = self.non_negative(&i.mass, &format!("{field}.mass"));
        let inertia = self.inertia(&i.inertia, &format!("{field}.inertia"), true)?;
        Some(Body { mass, com: Vec3::zero(), inertia }.moved(frame))
    }
}
