//! What a kernel computes and where: its `let`s in order (every sine and cosine first), cut
//! into parts of at most `max_lets` when it is longer, and the scratch slots through which a
//! part hands values to later parts. One plan serves the single-state and the batched
//! kernel alike; `function.rs` writes either from it.
//!
//! Invariants (asserted): every `let` belongs to exactly one part; a value read by a part
//! other than its own has a slot; with parts, every output has a slot (the entry function
//! reads the outputs from scratch).

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use skyarm_model::kernel_table::Output;

use super::kernel::{Kernel, Shape};
use super::render::{Mode, Renderer};
use crate::expr::{Graph, Id, Node};
use crate::stats::reachable;

pub(super) struct Plan<'g> {
    pub renderer: Renderer<'g>,
    /// The `let`s of each part, in order.
    pub parts: Vec<Vec<Id>>,
    pub slots: usize,
    /// Whether the kernel reads `qd` at all (a kernel of the state that does not names it
    /// `_qd`).
    pub reads_velocity: bool,
}

fn is_trig(graph: &Graph, id: Id) -> bool {
    matches!(graph.node(id), Node::Sin(_) | Node::Cos(_))
}

impl<'g> Plan<'g> {
    pub fn new(graph: &'g Graph, kernel: &Kernel, max_lets: usize, mode: Mode) -> Self {
        let roots = roots(kernel);
        let reached = reachable(graph, &roots);
        let lets: Vec<Id> = reached
            .iter()
            .copied()
            .filter(|&id| matches!(graph.node(id), Node::Add(..) | Node::Mul(..) | Node::Sin(_) | Node::Cos(_)))
            .collect();
        // Every sine and cosine first (they read only coordinates), so that one batched call
        // computes them side by side, in vector registers.
        let lets: Vec<Id> =
            lets.iter().copied().filter(|&id| is_trig(graph, id)).chain(lets.iter().copied().filter(|&id| !is_trig(graph, id))).collect();
        let parts: Vec<Vec<Id>> =
            if lets.len() <= max_lets { vec![lets.clone()] } else { lets.chunks(max_lets).map(<[Id]>::to_vec).collect() };
        let mut part_of = vec![usize::MAX; graph.len()];
        for (p, ids) in parts.iter().enumerate() {
            for id in ids {
                part_of[id.0 as usize] = p;
            }
        }
        let slot = if parts.len() == 1 { vec![None; graph.len()] } else { slots(graph, &lets, &roots, &part_of) };
        let slots = slot.iter().flatten().count();
        let reads_velocity = reached.iter().any(|&id| matches!(graph.node(id), Node::Velocity(_)));
        let renderer = Renderer { graph, inputs: kernel.inputs, slot, part_of, mode };
        let plan = Plan { renderer, parts, slots, reads_velocity };
        plan.check(&lets, &roots);
        plan
    }

    fn check(&self, lets: &[Id], roots: &[Id]) {
        let r = &self.renderer;
        assert_eq!(self.parts.iter().map(Vec::len).sum::<usize>(), lets.len(), "every let in one part");
        if self.parts.len() > 1 {
            for &id in lets {
                for child in children(r.graph, id) {
                    let c = through_negation(r.graph, child);
                    let owner = r.part_of[c.0 as usize];
                    assert!(
                        owner == usize::MAX || owner == r.part_of[id.0 as usize] || r.slot[c.0 as usize].is_some(),
                        "a value read across parts has a slot"
                    );
                }
            }
            for &root in roots {
                let c = through_negation(r.graph, root);
                assert!(r.part_of[c.0 as usize] == usize::MAX || r.slot[c.0 as usize].is_some(), "an output has a slot");
            }
        }
    }

    /// The statements of part `p`: one `sin_cos_all` for every angle of the part at its first
    /// sine or cosine, then a `let` per node, each value a later part reads stored in its slot.
    pub fn body(&self, p: usize) -> Vec<TokenStream> {
        let (graph, renderer, ids) = (self.renderer.graph, &self.renderer, &self.parts[p]);
        let store = |slot: Option<usize>, v: &proc_macro2::Ident, lines: &mut Vec<TokenStream>| {
            if let Some(slot) = slot {
                let slot = Literal::usize_unsuffixed(slot);
                lines.push(quote!(scratch[#slot] = #v;));
            }
        };
        let first_trig = ids.iter().copied().find(|&o| is_trig(graph, o));
        let mut lines = Vec::new();
        for &id in ids {
            match graph.node(id) {
                Node::Sin(_) | Node::Cos(_) => {
                    if first_trig != Some(id) {
                        continue;
                    }
                    let mut angles: Vec<u16> = Vec::new();
                    for &o in ids {
                        if let Node::Sin(k) | Node::Cos(k) = graph.node(o)
                            && !angles.contains(&k)
                        {
                            angles.push(k);
                        }
                    }
                    let (sines, cosines): (Vec<_>, Vec<_>) = angles.iter().map(|&k| Renderer::trig_names(k)).unzip();
                    let values = angles.iter().map(|&k| renderer.coordinate(k));
                    lines.push(quote!(let ([#(#sines),*], [#(#cosines),*]) = Trig::sin_cos_all([#(#values),*]);));
                    for &o in ids {
                        if let Node::Sin(k) | Node::Cos(k) = graph.node(o) {
                            let (sin, cos) = Renderer::trig_names(k);
                            let v = if matches!(graph.node(o), Node::Sin(_)) { sin } else { cos };
                            store(renderer.slot[o.0 as usize], &v, &mut lines);
                        }
                    }
                }
                _ => {
                    let v = Renderer::variable(id);
                    let e = renderer.expression(id, p);
                    lines.push(quote!(let #v = #e;));
                    store(renderer.slot[id.0 as usize], &v, &mut lines);
                }
            }
        }
        lines
    }

    /// The kernel's return value read as from part `part` (`parts.len()`: every value from
    /// scratch, as the entry function of a kernel in parts reads them).
    pub fn result(&self, kernel: &Kernel, part: usize) -> TokenStream {
        let values: Vec<TokenStream> = kernel.outputs.iter().map(|q| self.renderer.output_value(q, part)).collect();
        let fields = kernel.outputs.iter().map(|q| format_ident!("{}", q.name));
        match &kernel.shape {
            Shape::Aggregate(ty) => quote!(#ty { #(#fields: #values),* }),
            Shape::Table(Output::Pose) => {
                let (p, r) = (&values[0], &values[1]);
                quote!((#p, #r))
            }
            Shape::Table(Output::Quantities) => quote!(Quantities { #(#fields: #values),* }),
            Shape::Table(_) => {
                assert_eq!(values.len(), 1, "{}: one quantity", kernel.name);
                values[0].clone()
            }
        }
    }
}

fn roots(kernel: &Kernel) -> Vec<Id> {
    kernel.outputs.iter().flat_map(|q| q.entries.iter().copied()).collect()
}

/// Slots, numbered in order of first need: values read by a later part, then every output
/// not yet in one.
fn slots(graph: &Graph, lets: &[Id], roots: &[Id], part_of: &[usize]) -> Vec<Option<usize>> {
    let mut slot = vec![None; graph.len()];
    let mut next = 0;
    let mut give = |id: Id, slot: &mut Vec<Option<usize>>| {
        if part_of[id.0 as usize] != usize::MAX && slot[id.0 as usize].is_none() {
            slot[id.0 as usize] = Some(next);
            next += 1;
        }
    };
    for &id in lets {
        let p = part_of[id.0 as usize];
        for child in children(graph, id) {
            let c = through_negation(graph, child);
            if part_of[c.0 as usize] != usize::MAX && part_of[c.0 as usize] != p {
                give(c, &mut slot);
            }
        }
    }
    for &r in roots {
        give(through_negation(graph, r), &mut slot);
    }
    slot
}

fn children(graph: &Graph, id: Id) -> Vec<Id> {
    match graph.node(id) {
        Node::Add(a, b) | Node::Mul(a, b) => vec![a, b],
        Node::Neg(a) => vec![a],
        _ => vec![],
    }
}

fn through_negation(graph: &Graph, id: Id) -> Id {
    match graph.node(id) {
        Node::Neg(x) => x,
        _ => id,
    }
}
