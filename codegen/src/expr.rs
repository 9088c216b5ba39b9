//! The expression graph: an arena of nodes with hash-consing, in the manner of egg and
//! Cranelift. Equal expressions are one node (a `memo` maps each node to its id), so common
//! subexpression elimination is structural. Every constructor simplifies as it builds:
//! constants fold, `x*0`, `x*1`, `x+0` vanish, negations move outwards, commutative operands
//! are put in id order, and `k sin^2(a) + k cos^2(a)` folds to `k`.
//!
//! Invariant: a node's children have smaller ids than the node ("children before parents"),
//! so walking ids in increasing order is a topological order (what emission relies on).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A node id; prints as `v12` in generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

/// One operation. Leaves stand for the inputs of a kernel: generalized coordinate `k`,
/// its velocity, its acceleration (the inverse dynamics' input), and the sine and cosine of an angular coordinate (shared leaves, so each
/// angle's trigonometry is computed once).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, by its bit pattern (never NaN, never -0).
    Const(u64),
    /// `q[k]`.
    Coordinate(u16),
    /// `qd[k]`.
    Velocity(u16),
    /// `qdd[k]`.
    Acceleration(u16),
    /// `sin(q[k])`.
    Sin(u16),
    /// `cos(q[k])`.
    Cos(u16),
    Add(Id, Id),
    Mul(Id, Id),
    Neg(Id),
}

/// The arena. Nodes are only ever appended.
#[derive(Default, Debug, Clone)]
pub struct Graph {
    /// All nodes, children before parents.
    pub nodes: Vec<Node>,
    /// Node to id, so that building an existing expression returns the existing id.
    memo: HashMap<Node, Id, BuildHasherDefault<FxHasher>>,
}

impl Graph {
    pub fn new() -> Graph {
        Graph::default()
    }

    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.0 as usize]
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let id = Id(self.nodes.len() as u32);
        if let Node::Add(a, b) | Node::Mul(a, b) = node {
            debug_assert!(a < id && b < id, "children before parents");
        }
        self.nodes.push(node);
        self.memo.insert(node, id);
        id
    }

    pub fn constant(&mut self, value: f64) -> Id {
        debug_assert!(!value.is_nan(), "NaN constant in a derivation");
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Node::Const(value.to_bits()))
    }

    pub fn coordinate(&mut self, k: usize) -> Id {
        self.intern(Node::Coordinate(k as u16))
    }

    pub fn velocity(&mut self, k: usize) -> Id {
        self.intern(Node::Velocity(k as u16))
    }

    pub fn acceleration(&mut self, k: usize) -> Id {
        self.intern(Node::Acceleration(k as u16))
    }

    pub fn sin(&mut self, k: usize) -> Id {
        self.intern(Node::Sin(k as u16))
    }

    pub fn cos(&mut self, k: usize) -> Id {
        self.intern(Node::Cos(k as u16))
    }

    /// The value of a constant node.
    pub fn as_constant(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn is(&self, id: Id, value: f64) -> bool {
        self.as_constant(id) == Some(value)
    }

    pub fn neg(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(_) => {
                let v = self.as_constant(a).unwrap_or(0.0);
                self.constant(-v)
            }
            Node::Neg(x) => x,
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_constant(a), self.as_constant(b)) {
            return self.constant(x + y);
        }
        if self.is(a, 0.0) {
            return b;
        }
        if self.is(b, 0.0) {
            return a;
        }
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), _) if x == b => return self.constant(0.0),
            (_, Node::Neg(y)) if y == a => return self.constant(0.0),
            (Node::Neg(x), Node::Neg(y)) => {
                let sum = self.add(x, y);
                return self.neg(sum);
            }
            _ => {}
        }
        if let Some(k) = self.pythagorean(a, b) {
            return k;
        }
        if a == b {
            let two = self.constant(2.0);
            return self.mul(two, a);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.as_constant(a), self.as_constant(b)) {
            (Some(x), Some(y)) => return self.constant(x * y),
            (Some(x), None) | (None, Some(x)) if x == 0.0 => return self.constant(0.0),
            (Some(1.0), None) => return b,
            (None, Some(1.0)) => return a,
            (Some(-1.0), None) => return self.neg(b),
            (None, Some(-1.0)) => return self.neg(a),
            _ => {}
        }
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), _) => {
                let p = self.mul(x, b);
                return self.neg(p);
            }
            (_, Node::Neg(y)) => {
                let p = self.mul(a, y);
                return self.neg(p);
            }
            _ => {}
        }
        // c1 * (c2 * x) -> (c1 c2) * x, so constant factors never pile up.
        if let Some(c1) = self.as_constant(a).or(self.as_constant(b)) {
            let other = if self.as_constant(a).is_some() { b } else { a };
            if let Node::Mul(x, y) = self.node(other)
                && let Some(c2) = self.as_constant(x).or(self.as_constant(y))
            {
                let rest = if self.as_constant(x).is_some() { y } else { x };
                let c = self.constant(c1 * c2);
                return self.mul(c, rest);
            }
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// `x` as `(factor, k, is_sine)` when it is `factor * sin(q_k)^2` or `factor * cos(q_k)^2`
    /// (`factor` is `None` for a bare square).
    fn square_of_trig(&self, x: Id) -> Option<(Option<Id>, u16, bool)> {
        let square = |id: Id| match self.node(id) {
            Node::Mul(p, r) if p == r => match self.node(p) {
                Node::Sin(k) => Some((k, true)),
                Node::Cos(k) => Some((k, false)),
                _ => None,
            },
            _ => None,
        };
        if let Some((k, s)) = square(x) {
            return Some((None, k, s));
        }
        if let Node::Mul(p, r) = self.node(x) {
            if let Some((k, s)) = square(r) {
                return Some((Some(p), k, s));
            }
            if let Some((k, s)) = square(p) {
                return Some((Some(r), k, s));
            }
        }
        None
    }

    /// `f sin^2 + f cos^2 = f`.
    fn pythagorean(&mut self, a: Id, b: Id) -> Option<Id> {
        let (fa, ka, sa) = self.square_of_trig(a)?;
        let (fb, kb, sb) = self.square_of_trig(b)?;
        if ka != kb || sa == sb || fa != fb {
            return None;
        }
        Some(fa.unwrap_or_else(|| self.constant(1.0)))
    }

    /// Forward-mode derivative of `root`: each leaf's derivative comes from `seed`
    /// (`q_k -> dq_k`, `qd_k -> dqd_k`), and the chain rule does the rest. `memo` is shared
    /// across calls with the same seed so that a vector of expressions is differentiated
    /// with shared work.
    pub fn derivative(&mut self, root: Id, seed: &mut dyn FnMut(&mut Graph, Node) -> Id, memo: &mut HashMap<Id, Id>) -> Id {
        if let Some(&d) = memo.get(&root) {
            return d;
        }
        // Iterative post-order over the ids not yet differentiated, so deep graphs cannot
        // overflow the stack.
        let mut stack = vec![(root, false)];
        while let Some((id, children_done)) = stack.pop() {
            if memo.contains_key(&id) {
                continue;
            }
            let node = self.node(id);
            if !children_done {
                stack.push((id, true));
                match node {
                    Node::Add(a, b) | Node::Mul(a, b) => {
                        stack.push((a, false));
                        stack.push((b, false));
                    }
                    Node::Neg(a) => stack.push((a, false)),
                    _ => {}
                }
                continue;
            }
            let d = match node {
                Node::Const(_) => self.constant(0.0),
                Node::Coordinate(_) | Node::Velocity(_) | Node::Acceleration(_) => seed(self, node),
                Node::Sin(k) => {
                    let dq = seed(self, Node::Coordinate(k));
                    let c = self.cos(k as usize);
                    self.mul(c, dq)
                }
                Node::Cos(k) => {
                    let dq = seed(self, Node::Coordinate(k));
                    let s = self.sin(k as usize);
                    let p = self.mul(s, dq);
                    self.neg(p)
                }
                Node::Add(a, b) => self.add(memo[&a], memo[&b]),
                Node::Mul(a, b) => {
                    let (da, db) = (memo[&a], memo[&b]);
                    let l = self.mul(da, b);
                    let r = self.mul(a, db);
                    self.add(l, r)
                }
                Node::Neg(a) => self.neg(memo[&a]),
            };
            memo.insert(id, d);
        }
        memo[&root]
    }
}

impl Graph {
    /// Every node's value at `(q, qd)` and zero acceleration: an interpreter for tests and
    /// for checking a derivation before any code is emitted.
    pub fn evaluate(&self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        self.evaluate_accelerated(q, qd, &vec![0.0; q.len()])
    }

    /// Every node's value at `(q, qd, qdd)`.
    pub fn evaluate_accelerated(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::with_capacity(self.nodes.len());
        for node in &self.nodes {
            let x = match *node {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Coordinate(k) => q[k as usize],
                Node::Velocity(k) => qd[k as usize],
                Node::Acceleration(k) => qdd[k as usize],
                Node::Sin(k) => q[k as usize].sin(),
                Node::Cos(k) => q[k as usize].cos(),
                Node::Add(a, b) => v[a.0 as usize] + v[b.0 as usize],
                Node::Mul(a, b) => v[a.0 as usize] * v[b.0 as usize],
                Node::Neg(a) => -v[a.0 as usize],
            };
            v.push(x);
        }
        v
    }
}

/// The Fx hash of rustc: fast for small keys like these nodes.
#[derive(Default)]
pub struct FxHasher {
    hash: u64,
}

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.write_u64(i as u64);
    }
    fn write_u16(&mut self, i: u16) {
        self.write_u64(i as u64);
    }
    fn write_u32(&mut self, i: u32) {
        self.write_u64(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.hash = (self.hash.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
    fn finish(&self) -> u64 {
        self.hash
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_expressions_are_one_node() {
        let mut g = Graph::new();
        let (x, y) = (g.coordinate(0), g.coordinate(1));
        let a = g.mul(x, y);
        let b = g.mul(y, x);
        assert_eq!(a, b);
        let s1 = g.add(a, x);
        let s2 = g.add(x, b);
        assert_eq!(s1, s2);
    }

    #[test]
    fn identities_fold() {
        let mut g = Graph::new();
        let x = g.coordinate(0);
        let (zero, one) = (g.constant(0.0), g.constant(1.0));
        assert_eq!(g.mul(x, one), x);
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.sub(x, x), zero);
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let six = g.constant(6.0);
        let tx = g.mul(two, x);
        let sx = g.mul(six, x);
        assert_eq!(g.mul(three, tx), sx);
        let nx = g.neg(x);
        assert_eq!(g.neg(nx), x);
    }

    #[test]
    fn sine_squared_plus_cosine_squared_folds() {
        let mut g = Graph::new();
        let (s, c, f) = (g.sin(4), g.cos(4), g.coordinate(7));
        let ss = g.mul(s, s);
        let cc = g.mul(c, c);
        let one = g.constant(1.0);
        assert_eq!(g.add(ss, cc), one);
        let fss = g.mul(f, ss);
        let fcc = g.mul(cc, f);
        assert_eq!(g.add(fcc, fss), f);
    }

    #[test]
    fn derivative_follows_the_chain_rule() {
        let mut g = Graph::new();
        // d/dt [x sin(y) cos(y)^2] at q = (0.7, 0.3), qd = (1.1, -0.4)
        let (x, s, c) = (g.coordinate(0), g.sin(1), g.cos(1));
        let cc = g.mul(c, c);
        let sc = g.mul(s, cc);
        let e = g.mul(x, sc);
        let mut memo = HashMap::new();
        let d = g.derivative(
            e,
            &mut |g, leaf| match leaf {
                Node::Coordinate(k) => g.velocity(k as usize),
                _ => g.constant(0.0),
            },
            &mut memo,
        );
        let (q, qd) = ([0.7f64, 0.3], [1.1f64, -0.4]);
        let want = qd[0] * q[1].sin() * q[1].cos().powi(2) + q[0] * qd[1] * (q[1].cos().powi(3) - 2.0 * q[1].sin().powi(2) * q[1].cos());
        let got = g.evaluate(&q, &qd)[d.0 as usize];
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
    }
}
