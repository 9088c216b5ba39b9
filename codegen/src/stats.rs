//! Operation counts of generated kernels. "Before" counts the expressions as derived, as
//! trees: every shared subexpression is counted at each of its uses, which is what a
//! derivation without common-subexpression elimination would emit. "After" counts the
//! straight-line code actually emitted: each reachable node once, negations folded into
//! subtractions where they feed an addition.

use serde::Serialize;

use crate::expr::{Graph, Id, Node};

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct OpCount {
    /// Additions and subtractions.
    pub add: f64,
    pub mul: f64,
    /// Divisions (the derivations need none).
    pub div: f64,
    /// Negations that remain (not folded into a subtraction).
    pub neg: f64,
    /// Sine and cosine evaluations.
    pub trig: f64,
}

impl OpCount {
    pub fn total(&self) -> f64 {
        self.add + self.mul + self.div + self.neg + self.trig
    }
}

impl std::ops::Add for OpCount {
    type Output = OpCount;
    fn add(self, o: OpCount) -> OpCount {
        OpCount { add: self.add + o.add, mul: self.mul + o.mul, div: self.div + o.div, neg: self.neg + o.neg, trig: self.trig + o.trig }
    }
}

/// The nodes reachable from `roots`, in increasing id order (a topological order).
pub fn reachable(graph: &Graph, roots: &[Id]) -> Vec<Id> {
    let mut seen = vec![false; graph.len()];
    let mut stack: Vec<Id> = roots.to_vec();
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut seen[id.0 as usize], true) {
            continue;
        }
        match graph.node(id) {
            Node::Add(a, b) | Node::Mul(a, b) => stack.extend([a, b]),
            Node::Neg(a) => stack.push(a),
            _ => {}
        }
    }
    (0..graph.len()).filter(|&i| seen[i]).map(|i| Id(i as u32)).collect()
}

/// Counts of the emitted straight-line code for `roots`.
pub fn after(graph: &Graph, roots: &[Id]) -> OpCount {
    let nodes = reachable(graph, roots);
    let mut count = OpCount::default();
    let mut neg_only_in_adds = vec![true; graph.len()];
    for &id in &nodes {
        match graph.node(id) {
            Node::Mul(a, b) => {
                count.mul += 1.0;
                neg_only_in_adds[a.0 as usize] = false;
                neg_only_in_adds[b.0 as usize] = false;
            }
            Node::Neg(a) => neg_only_in_adds[a.0 as usize] = false,
            _ => {}
        }
    }
    for &r in roots {
        neg_only_in_adds[r.0 as usize] = false;
    }
    for &id in &nodes {
        match graph.node(id) {
            Node::Add(..) => count.add += 1.0,
            Node::Neg(_) if !neg_only_in_adds[id.0 as usize] => count.neg += 1.0,
            Node::Sin(_) | Node::Cos(_) => count.trig += 1.0,
            _ => {}
        }
    }
    count
}

/// The fused kernels' arithmetic (README, "Fused kernels"): the sums written as fused
/// multiply-adds, the other sums, and the products still computed (a product whose every
/// use was fused into a sum is gone).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FusedCount {
    pub fma: f64,
    pub add: f64,
    pub mul: f64,
}

/// [`FusedCount`] of the code for `roots`, choosing each sum's product as the emitter does
/// (`emit/render.rs`: a direct product before a negated one, the first operand before the
/// second), on the kernel as one function (a kernel split into parts fuses a little less:
/// across a part's boundary the factors are not at hand).
pub fn fused(graph: &Graph, roots: &[Id]) -> FusedCount {
    let nodes = reachable(graph, roots);
    let through = |x: Id| match graph.node(x) {
        Node::Neg(y) => y,
        _ => x,
    };
    let product = |m: Id, negated: bool| match graph.node(m) {
        Node::Mul(..) if !negated => Some(m),
        Node::Neg(p) if negated && matches!(graph.node(p), Node::Mul(..)) => Some(p),
        _ => None,
    };
    // Whether a product's value is read other than as the product of a fused sum.
    let mut read = vec![false; graph.len()];
    let mut count = FusedCount::default();
    for &id in &nodes {
        match graph.node(id) {
            Node::Add(a, b) => {
                let chosen = [(a, b, false), (b, a, false), (a, b, true), (b, a, true)]
                    .into_iter()
                    .find_map(|(m, other, negated)| product(m, negated).map(|_| other));
                match chosen {
                    Some(other) => {
                        count.fma += 1.0;
                        read[through(other).0 as usize] = true;
                    }
                    None => {
                        count.add += 1.0;
                        read[through(a).0 as usize] = true;
                        read[through(b).0 as usize] = true;
                    }
                }
            }
            Node::Mul(a, b) => {
                read[through(a).0 as usize] = true;
                read[through(b).0 as usize] = true;
            }
            _ => {}
        }
    }
    for &r in roots {
        read[through(r).0 as usize] = true;
    }
    count.mul = nodes.iter().filter(|&&id| matches!(graph.node(id), Node::Mul(..)) && read[id.0 as usize]).count() as f64;
    count
}

/// Counts of the same expressions as unshared trees.
pub fn before(graph: &Graph, roots: &[Id]) -> OpCount {
    let nodes = reachable(graph, roots);
    let mut tree = vec![OpCount::default(); graph.len()];
    for &id in &nodes {
        let own = match graph.node(id) {
            Node::Add(a, b) => tree[a.0 as usize] + tree[b.0 as usize] + OpCount { add: 1.0, ..Default::default() },
            Node::Mul(a, b) => tree[a.0 as usize] + tree[b.0 as usize] + OpCount { mul: 1.0, ..Default::default() },
            Node::Neg(a) => tree[a.0 as usize] + OpCount { neg: 1.0, ..Default::default() },
            Node::Sin(_) | Node::Cos(_) => OpCount { trig: 1.0, ..Default::default() },
            _ => OpCount::default(),
        };
        tree[id.0 as usize] = own;
    }
    roots.iter().fold(OpCount::default(), |acc, r| acc + tree[r.0 as usize])
}

/// The operations `skyarm_model::derivatives::forward_dynamics_derivatives` adds to the
/// closed-form kernels it calls, counted from its loops for `nq` coordinates and `nu`
/// rotors: the Cholesky factor of `M`, `L^-1` and `M^-1` (square roots counted as
/// divisions), `B w - c - g - D qd`, `qdd`, the turn of the thrust and the three products
/// with `M^-1`. (Sums start from zero, so each dot product of length `k` is `k` multiplies
/// and `k` additions.)
pub fn forward_dynamics_solve(nq: usize, nu: usize) -> OpCount {
    let n = nq;
    let (mut add, mut mul, mut div, mut neg) = (0usize, 0usize, 0usize, 0usize);
    for j in 0..n {
        // The pivot, its square root and reciprocal, the column below it.
        (add, mul, div) = (add + j, mul + j, div + 2);
        (add, mul) = (add + (n - 1 - j) * j, mul + (n - 1 - j) * (j + 1));
        // L^-1, column j.
        for i in j + 1..n {
            (add, mul) = (add + (i - j), mul + (i - j) + 1);
        }
        // M^-1 = L^-T L^-1, row j up to the diagonal.
        (add, mul) = (add + (j + 1) * (n - j), mul + (j + 1) * (n - j));
    }
    // B w - c - g - D qd.
    neg += n;
    (add, mul) = (add + n + 6 * nu + (n - 6), mul + n + 6 * nu);
    // qdd = M^-1 (...).
    (add, mul) = (add + n * n, mul + n * n);
    // -dtau_dq (its last nq - 3 columns), plus (dG_w / d eta_j) u in the attitude columns.
    neg += n * (n - 3);
    (add, mul) = (add + 18 * nu + 18, mul + 18 * nu);
    // M^-1 times d(B w)/dq - dtau_dq (its last nq - 3 columns), -dtau_dqd, and B
    // (M^-1[:, 0..6] G_w; the joint columns are copied).
    (add, mul) = (add + n * n * (n - 3) + n * n * n + n * 6 * nu, mul + n * n * (n - 3) + n * n * n + n * 6 * nu);
    neg += n * n;
    OpCount { add: add as f64, mul: mul as f64, div: div as f64, neg: neg as f64, trig: 0.0 }
}
