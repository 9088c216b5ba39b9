//! A URDF robot as skyarm's base and arm (docs/spec.md, "From a URDF"): the chain of joints
//! from `base_link` to `tip_link`, each `T(q) = T(xyz, rpy) * Rot(axis, q)` (URDF's joint
//! convention, the child link frame rigid with the moved joint frame), and every link off that
//! chain fixed to the link it hangs from (the parallel-axis theorem, `assemble.rs`).
//!
//! Parsed with roxmltree, which keeps every node's byte range, so that each fault names the
//! URDF's file, line and column. urdf-rs (serde over quick-xml) gives no positions for
//! semantic faults and expands nothing more; xacro is not expanded here either, and an
//! unexpanded file is refused as such. Meshes, visuals, collisions, materials,
//! transmissions and gazebo tags are skipped without a word: they do not change the dynamics.

use std::collections::{HashMap, HashSet};

use crate::assemble::{Body, FrameJoint, inertia_fault};
use crate::error::SpecError;
use crate::linalg::{Mat3, Pose, Vec3};
use crate::model::{JointKind, joint_frames};

/// The links and joints of one URDF.
#[derive(Debug)]
pub struct Urdf {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// Per link, the joint whose child it is.
    parent: HashMap<usize, usize>,
}

#[derive(Debug)]
pub struct Link {
    pub name: String,
    /// In the link's frame; [`Body::NONE`] when the link has no `<inertial>`.
    pub body: Body,
}

#[derive(Debug)]
pub struct Joint {
    pub name: String,
    /// `None` for a fixed joint.
    pub kind: Option<JointKind>,
    pub parent: usize,
    pub child: usize,
    /// `T(xyz, rpy)` of `<origin>`.
    pub origin: Pose<f64>,
    /// Unit, in the joint frame (URDF's default `1 0 0` when absent); `None` for a fixed joint.
    pub axis: Option<Vec3<f64>>,
    pub limits: Option<[f64; 2]>,
    pub damping: f64,
}

/// What the spec takes from a URDF: the base body in the base link's frame, the joints from
/// the base link to the tip link (fixed ones included), and the joints off that chain that
/// were held at zero.
#[derive(Debug)]
pub struct ChainOf {
    pub base: Body,
    pub joints: Vec<FrameJoint>,
    pub held: Vec<String>,
}

/// Locates faults in the URDF's text.
struct Faults<'a> {
    file: &'a str,
    doc: &'a roxmltree::Document<'a>,
    lines: Vec<&'a str>,
    errors: Vec<SpecError>,
}

impl Faults<'_> {
    fn at(&mut self, pos: usize, field: &str, message: impl Into<String>) {
        let p = self.doc.text_pos_at(pos);
        let source_line = self.lines.get(p.row as usize - 1).map(|s| s.to_string());
        self.errors.push(SpecError {
            file: self.file.to_string(),
            line: p.row as u64,
            column: p.col as u64,
            field: field.to_string(),
            message: message.into(),
            source_line,
        });
    }

    /// An attribute as text (`None`, with a fault, when missing and required).
    fn attr<'n>(&mut self, node: roxmltree::Node<'n, '_>, name: &str, field: &str) -> Option<&'n str> {
        let v = node.attribute(name);
        if v.is_none() {
            self.at(node.range().start, field, format!("<{}> is missing its `{name}` attribute", node.tag_name().name()));
        }
        v
    }

    /// `N` finite numbers separated by spaces, from attribute `name` (`default` when absent).
    fn numbers<const N: usize>(&mut self, node: roxmltree::Node, name: &str, field: &str, default: Option<[f64; N]>) -> Option<[f64; N]> {
        let Some(a) = node.attribute_node(name) else {
            if default.is_none() {
                self.at(node.range().start, field, format!("<{}> is missing its `{name}` attribute", node.tag_name().name()));
            }
            return default;
        };
        let words: Vec<&str> = a.value().split_whitespace().collect();
        let parsed: Vec<Option<f64>> = words.iter().map(|w| w.parse::<f64>().ok().filter(|x| x.is_finite())).collect();
        if words.len() != N || parsed.iter().any(Option::is_none) {
            let what = if N == 1 { "a finite number".to_string() } else { format!("{N} finite numbers separated by spaces") };
            self.at(a.range_value().start, &format!("{field}.{name}"), format!("must be {what}, got {:?}", a.value()));
            return None;
        }
        Some(std::array::from_fn(|k| parsed[k].unwrap_or(0.0)))
    }

    /// `<origin xyz rpy>` of `node`, identity when absent.
    fn origin(&mut self, node: roxmltree::Node, field: &str) -> Option<Pose<f64>> {
        let Some(o) = child(node, "origin") else { return Some(Pose::identity()) };
        let xyz = self.numbers::<3>(o, "xyz", &format!("{field}.origin"), Some([0.0; 3]));
        let rpy = self.numbers::<3>(o, "rpy", &format!("{field}.origin"), Some([0.0; 3]));
        Some(Pose::from_xyz_rpy(xyz?, rpy?))
    }
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// Parses the URDF `text` (`file` names it in messages).
pub fn parse(text: &str, file: &str) -> Result<Urdf, Vec<SpecError>> {
    let lines: Vec<&str> = text.lines().collect();
    let doc = match roxmltree::Document::parse(text) {
        Ok(doc) => doc,
        Err(e) => {
            let p = e.pos();
            let message = match &e {
                roxmltree::Error::UnknownNamespace(prefix, _) if prefix == "xacro" => {
                    "unexpanded xacro: run `xacro FILE > robot.urdf` and point the spec at the result".to_string()
                }
                _ => format!("not well-formed XML: {e}"),
            };
            let source_line = lines.get(p.row as usize - 1).map(|s| s.to_string());
            return Err(vec![SpecError {
                file: file.into(),
                line: p.row as u64,
                column: p.col as u64,
                field: "(xml)".into(),
                message,
                source_line,
            }]);
        }
    };
    let mut f = Faults { file, doc: &doc, lines, errors: Vec::new() };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        f.at(root.range().start, "(root)", format!("the root element must be <robot>, got <{}>", root.tag_name().name()));
        return Err(f.errors);
    }
    refuse_xacro(&mut f, root);
    if !f.errors.is_empty() {
        return Err(f.errors);
    }
    let mut links: Vec<Link> = Vec::new();
    let mut link_nodes = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();
    for node in root.children().filter(|c| c.is_element() && c.tag_name().name() == "link") {
        let Some(name) = f.attr(node, "name", "link") else { continue };
        let field = format!("link[{name}]");
        if index.contains_key(name) {
            f.at(node.range().start, &field, format!("two links are named {name:?}"));
            continue;
        }
        let body = link_body(&mut f, node, &field).unwrap_or(Body::NONE);
        index.insert(name.to_string(), links.len());
        links.push(Link { name: name.to_string(), body });
        link_nodes.push(node);
    }
    let mut joints: Vec<Joint> = Vec::new();
    let mut parent: HashMap<usize, usize> = HashMap::new();
    let mut joint_names: HashSet<String> = HashSet::new();
    for node in root.children().filter(|c| c.is_element() && c.tag_name().name() == "joint") {
        let Some(name) = f.attr(node, "name", "joint") else { continue };
        let field = format!("joint[{name}]");
        if !joint_names.insert(name.to_string()) {
            f.at(node.range().start, &field, format!("two joints are named {name:?}"));
            continue;
        }
        let Some(joint) = joint(&mut f, node, &field, &index) else { continue };
        if let Some(&other) = parent.get(&joint.child) {
            f.at(
                node.range().start,
                &format!("{field}.child"),
                format!(
                    "link {:?} has two parents, joints {:?} and {name:?}: a URDF is a tree",
                    links[joint.child].name, joints[other].name
                ),
            );
            continue;
        }
        parent.insert(joint.child, joints.len());
        joints.push(joint);
    }
    let urdf = Urdf { name: root.attribute("name").unwrap_or("").to_string(), links, joints, parent };
    // A loop: walking up from a link of it never reaches a root.
    for (k, node) in link_nodes.iter().enumerate() {
        if urdf.ancestors(k).is_none() {
            f.at(
                node.range().start,
                &format!("link[{}]", urdf.links[k].name),
                "is its own ancestor: the joints form a loop, and a URDF is a tree",
            );
            break;
        }
    }
    if f.errors.is_empty() { Ok(urdf) } else { Err(f.errors) }
}

/// `xacro:` elements and `${...}` / `$(...)` substitutions left in the file.
fn refuse_xacro(f: &mut Faults, root: roxmltree::Node) {
    for node in root.descendants().filter(|n| n.is_element()) {
        if node.tag_name().namespace().is_some_and(|ns| ns.contains("xacro")) {
            f.at(
                node.range().start,
                "(xacro)",
                format!("unexpanded xacro <{}>: run `xacro FILE > robot.urdf` and point the spec at the result", node.tag_name().name()),
            );
            return;
        }
        for a in node.attributes() {
            if a.value().contains("${") || a.value().contains("$(") {
                f.at(
                    a.range_value().start,
                    "(xacro)",
                    format!("unexpanded xacro expression {:?}: run `xacro FILE > robot.urdf` and point the spec at the result", a.value()),
                );
                return;
            }
        }
    }
}

/// `<inertial>`: `<origin>` places the centre of mass and the inertia's axes in the link.
fn link_body(f: &mut Faults, node: roxmltree::Node, field: &str) -> Option<Body> {
    let inertial = child(node, "inertial")?;
    let field = format!("{field}.inertial");
    let frame = f.origin(inertial, &field)?;
    let mass = match child(inertial, "mass") {
        Some(m) => f.numbers::<1>(m, "value", &format!("{field}.mass"), None)?[0],
        None => {
            f.at(inertial.range().start, &field, "<inertial> has no <mass value=\"...\"/>");
            return None;
        }
    };
    if mass < 0.0 {
        let at = child(inertial, "mass").map_or(inertial.range().start, |m| m.range().start);
        f.at(at, &format!("{field}.mass"), format!("mass must not be negative, got {mass}"));
        return None;
    }
    let Some(i) = child(inertial, "inertia") else {
        f.at(inertial.range().start, &field, "<inertial> has no <inertia ixx=... ixy=... ixz=... iyy=... iyz=... izz=.../>");
        return None;
    };
    let mut values = [0.0; 6];
    for (k, name) in ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"].into_iter().enumerate() {
        values[k] = f.numbers::<1>(i, name, &format!("{field}.inertia"), None)?[0];
    }
    let inertia = Mat3::from_inertia(values);
    if let Some(fault) = inertia_fault(&inertia, true) {
        f.at(i.range().start, &format!("{field}.inertia"), fault);
        return None;
    }
    Some(Body { mass, com: Vec3::zero(), inertia }.moved(frame))
}

fn joint(f: &mut Faults, node: roxmltree::Node, field: &str, index: &HashMap<String, usize>) -> Option<Joint> {
    let kind_text = f.attr(node, "type", field)?;
    let (kind, continuous) = match kind_text {
        "revolute" => (Some(JointKind::Revolute), false),
        "continuous" => (Some(JointKind::Revolute), true),
        "prismatic" => (Some(JointKind::Prismatic), false),
        "fixed" => (None, false),
        "floating" | "planar" => {
            let at = node.attribute_node("type").map_or(node.range().start, |a| a.range_value().start);
            f.at(at, &format!("{field}.type"), format!("a {kind_text} joint has more than one degree of freedom: skyarm flies arms of revolute, continuous, prismatic and fixed joints (the floating base is the platform itself)"));
            return None;
        }
        other => {
            let at = node.attribute_node("type").map_or(node.range().start, |a| a.range_value().start);
            f.at(
                at,
                &format!("{field}.type"),
                format!("unknown joint type {other:?} (URDF has revolute, continuous, prismatic, fixed, floating, planar)"),
            );
            return None;
        }
    };
    let mut link = |tag: &str| -> Option<usize> {
        let Some(n) = child(node, tag) else {
            f.at(node.range().start, &format!("{field}.{tag}"), format!("<joint> has no <{tag} link=\"...\"/>"));
            return None;
        };
        let name = f.attr(n, "link", &format!("{field}.{tag}"))?;
        let found = index.get(name).copied();
        if found.is_none() {
            let at = n.attribute_node("link").map_or(n.range().start, |a| a.range_value().start);
            f.at(at, &format!("{field}.{tag}"), format!("no link is named {name:?}"));
        }
        found
    };
    let (parent, child_link) = (link("parent"), link("child"));
    let origin = f.origin(node, field);
    let axis = match child(node, "axis") {
        Some(a) => {
            let v = f.numbers::<3>(a, "xyz", &format!("{field}.axis"), Some([1.0, 0.0, 0.0]))?;
            match (kind, Vec3(v).direction()) {
                (None, _) => None,
                (Some(_), Some(axis)) => Some(axis),
                (Some(_), None) => {
                    f.at(a.range().start, &format!("{field}.axis"), "joint axis must not be zero");
                    return None;
                }
            }
        }
        None => kind.map(|_| Vec3::unit(0)),
    };
    let limits = match (child(node, "limit"), kind, continuous) {
        (Some(l), Some(_), false) => {
            let lower = f.numbers::<1>(l, "lower", &format!("{field}.limit"), Some([0.0]))?[0];
            let upper = f.numbers::<1>(l, "upper", &format!("{field}.limit"), Some([0.0]))?[0];
            if lower >= upper {
                f.at(l.range().start, &format!("{field}.limit"), format!("lower = {lower} must be below upper = {upper}"));
                return None;
            }
            Some([lower, upper])
        }
        _ => None,
    };
    let damping = match child(node, "dynamics") {
        Some(d) => {
            let c = f.numbers::<1>(d, "damping", &format!("{field}.dynamics"), Some([0.0]))?[0];
            if c < 0.0 {
                f.at(d.range().start, &format!("{field}.dynamics.damping"), format!("damping must not be negative, got {c}"));
                return None;
            }
            c
        }
        None => 0.0,
    };
    let name = node.attribute("name").unwrap_or_default().to_string();
    Some(Joint { name, kind, parent: parent?, child: child_link?, origin: origin?, axis, limits, damping })
}

impl Urdf {
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The joints from the root down to `link` (`None`: a loop).
    fn ancestors(&self, link: usize) -> Option<Vec<usize>> {
        let mut path = Vec::new();
        let mut at = link;
        while let Some(&j) = self.parent.get(&at) {
            path.push(j);
            if path.len() > self.joints.len() {
                return None;
            }
            at = self.joints[j].parent;
        }
        path.reverse();
        Some(path)
    }

    /// The joints from `base` down to `tip`, or why there are none.
    pub fn path(&self, base: usize, tip: usize) -> Result<Vec<usize>, String> {
        let down = self.ancestors(tip).unwrap_or_default();
        if base == tip {
            return Ok(Vec::new());
        }
        match down.iter().position(|&j| self.joints[j].parent == base) {
            Some(start) => Ok(down[start..].to_vec()),
            None => Err(format!(
                "link {:?} does not hang from link {:?}: no chain of joints leads from the base link to the tip link",
                self.links[tip].name, self.links[base].name
            )),
        }
    }

    /// Link `link` with everything below it except through the joint `except`, in its frame;
    /// the moving joints so held at zero go into `held`.
    fn subtree(&self, link: usize, except: Option<usize>, held: &mut Vec<String>) -> Body {
        let mut body = Body::NONE;
        let mut stack = vec![(link, Pose::identity())];
        while let Some((l, pose)) = stack.pop() {
            body = body.merged(&self.links[l].body.moved(pose));
            for (j, joint) in self.joints.iter().enumerate() {
                if joint.parent == l && Some(j) != except {
                    if joint.kind.is_some() {
                        held.push(joint.name.clone());
                    }
                    // Held at zero: `Rot(axis, 0) = 1`, the child sits at the joint's origin.
                    stack.push((joint.child, pose.compose(joint.origin)));
                }
            }
        }
        body
    }

    /// The base body and the arm from `base` to `tip` (docs/spec.md, "From a URDF").
    pub fn chain(&self, base: usize, tip: usize) -> Result<ChainOf, String> {
        let path = self.path(base, tip)?;
        let mut held = Vec::new();
        let base_body = self.subtree(base, path.first().copied(), &mut held);
        let joints = path
            .iter()
            .enumerate()
            .map(|(k, &j)| {
                let joint = &self.joints[j];
                let body = self.subtree(joint.child, path.get(k + 1).copied(), &mut held);
                let (origin, after) = joint_frames(joint.origin, joint.axis);
                FrameJoint {
                    name: joint.name.clone(),
                    kind: joint.kind,
                    origin,
                    after,
                    dh: None,
                    limits: joint.limits,
                    damping: joint.damping,
                    body,
                }
            })
            .collect();
        Ok(ChainOf { base: base_body, joints, held })
    }
}
