//! Rendering of the expression graph's nodes as Rust: operands, the right-hand side of each
//! `let`, literals, and the output values and types of a kernel. Pure mapping of nodes to
//! tokens; which nodes a kernel computes, and where, is `plan.rs`'s.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use skyarm_model::kernel_table::{Dim, Output};

use super::kernel::Inputs;
use crate::derive::Quantity;
use crate::expr::{Graph, Id, Node};

/// How a kernel's body is written.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Mode {
    /// On one state, `Real` a float.
    Single,
    /// On one state, every sum with a product for an operand in the same part written as
    /// one fused multiply-add (`mul_add`, from `skyarm_model::fused`), every function
    /// compiled for FMA.
    Fused,
    /// On `Real = Lanes<_, L>`: constants splatted, the instruction set's attributes on every
    /// function.
    Batched,
}

/// Names and renders nodes of one kernel.
pub(super) struct Renderer<'g> {
    pub graph: &'g Graph,
    pub inputs: Inputs,
    /// `Some(k)`: the value lives in scratch slot `k` when read from another part.
    pub slot: Vec<Option<usize>>,
    /// Which part computes each node (`usize::MAX`: none, a leaf or a negation).
    pub part_of: Vec<usize>,
    pub mode: Mode,
}

impl Renderer<'_> {
    /// Coordinate `k` as the kernel reads it: `q[k]`, or `eta[k - 3]` for a kernel of the
    /// attitude alone.
    pub fn coordinate(&self, k: u16) -> TokenStream {
        match self.inputs {
            Inputs::Attitude => {
                let i = Literal::usize_unsuffixed(k as usize - 3);
                quote!(eta[#i])
            }
            _ => {
                let i = Literal::usize_unsuffixed(k as usize);
                quote!(q[#i])
            }
        }
    }

    pub fn variable(id: Id) -> Ident {
        format_ident!("v{}", id.0)
    }

    pub fn trig_names(k: u16) -> (Ident, Ident) {
        (format_ident!("sin_q{}", k), format_ident!("cos_q{}", k))
    }

    /// A node used as an operand inside part `part`.
    pub fn operand(&self, id: Id, part: usize) -> TokenStream {
        let node = self.graph.node(id);
        match node {
            Node::Const(bits) => self.constant(f64::from_bits(bits)),
            Node::Coordinate(k) => self.coordinate(k),
            Node::Velocity(k) => {
                let i = Literal::usize_unsuffixed(k as usize);
                quote!(qd[#i])
            }
            Node::Acceleration(k) => {
                let i = Literal::usize_unsuffixed(k as usize);
                quote!(qdd[#i])
            }
            Node::Neg(x) => {
                let inner = self.operand(x, part);
                quote!(-#inner)
            }
            _ => {
                if self.part_of[id.0 as usize] != part
                    && let Some(s) = self.slot[id.0 as usize]
                {
                    let s = Literal::usize_unsuffixed(s);
                    return quote!(scratch[#s]);
                }
                let name = match node {
                    Node::Sin(k) => Self::trig_names(k).0,
                    Node::Cos(k) => Self::trig_names(k).1,
                    _ => Self::variable(id),
                };
                quote!(#name)
            }
        }
    }

    /// A constant: a literal of `Real`, or of the lanes' scalar in every lane (a literal of
    /// the scalar type rounds as the single-state kernel's does).
    pub fn constant(&self, v: f64) -> TokenStream {
        let lit = literal(v);
        match self.mode {
            Mode::Single | Mode::Fused => lit,
            Mode::Batched => quote!(Real::splat(#lit)),
        }
    }

    /// The right-hand side of the `let` for an `Add` or `Mul` node.
    pub fn expression(&self, id: Id, part: usize) -> TokenStream {
        match self.graph.node(id) {
            Node::Add(a, b) => {
                if self.mode == Mode::Fused
                    && let Some((x, y, c)) = self.fusion(a, b, part)
                {
                    return quote!(mul_add(#x, #y, #c));
                }
                let negated = |x: Id| match self.graph.node(x) {
                    Node::Neg(y) => Some(self.operand(y, part)),
                    Node::Const(bits) if f64::from_bits(bits) < 0.0 => Some(self.constant(-f64::from_bits(bits))),
                    _ => None,
                };
                match (negated(a), negated(b)) {
                    (_, Some(nb)) => {
                        let a = self.operand(a, part);
                        quote!(#a - #nb)
                    }
                    (Some(na), None) => {
                        let b = self.operand(b, part);
                        quote!(#b - #na)
                    }
                    (None, None) => {
                        let (a, b) = (self.operand(a, part), self.operand(b, part));
                        quote!(#a + #b)
                    }
                }
            }
            Node::Mul(a, b) => {
                let (a, b) = (self.operand(a, part), self.operand(b, part));
                quote!(#a * #b)
            }
            other => unreachable!("no let for {other:?}"),
        }
    }

    /// `a + b` as `x y + c`, where `a` or `b` is a product (or a negated one) computed in
    /// `part` itself, whose factors are therefore at hand there: the product's own `let`
    /// stays, and is dead where this was its only use. A direct product is taken before a
    /// negated one, `a` before `b`.
    fn fusion(&self, a: Id, b: Id, part: usize) -> Option<(TokenStream, TokenStream, TokenStream)> {
        let here = |m: Id| self.part_of[m.0 as usize] == part;
        let product = |m: Id, negated: bool| match self.graph.node(m) {
            Node::Mul(x, y) if !negated && here(m) => Some((self.operand(x, part), y)),
            Node::Neg(p) if negated => match self.graph.node(p) {
                Node::Mul(x, y) if here(p) => Some((self.negated(x, part), y)),
                _ => None,
            },
            _ => None,
        };
        [(a, b, false), (b, a, false), (a, b, true), (b, a, true)]
            .into_iter()
            .find_map(|(m, c, negated)| product(m, negated).map(|(x, y)| (x, self.operand(y, part), self.operand(c, part))))
    }

    /// `-x` as an operand: a constant's negation, a negation's operand, or `-x`.
    fn negated(&self, x: Id, part: usize) -> TokenStream {
        match self.graph.node(x) {
            Node::Const(bits) => self.constant(-f64::from_bits(bits)),
            Node::Neg(y) => self.operand(y, part),
            _ => {
                let x = self.operand(x, part);
                quote!(-#x)
            }
        }
    }

    /// The value of one output quantity, read as from part `part`: an array, or an array of
    /// rows.
    pub fn output_value(&self, quantity: &Quantity, part: usize) -> TokenStream {
        let value = |id: Id| self.operand(id, part);
        if quantity.cols == 1 {
            let entries = quantity.entries.iter().map(|&id| value(id));
            return quote!([#(#entries),*]);
        }
        let rows = quantity.entries.chunks(quantity.cols).map(|row| {
            let entries = row.iter().map(|&id| value(id));
            quote!([#(#entries),*])
        });
        quote!([#(#rows),*])
    }
}

/// An `f64` literal as the kernels write it: the magnitude unsuffixed (so that it types as
/// either precision), a minus in front of a negative value (-0.0 written 0.0: the same value
/// in every sum and product of a kernel).
pub(super) fn literal(v: f64) -> TokenStream {
    signed(v.abs(), v < 0.0)
}

/// A float literal that reads back as `x` bit for bit, the sign of zero included, infinities
/// as constants (the parameters' `u_max` may be infinite).
pub(super) fn float(x: f64) -> TokenStream {
    if x.is_infinite() {
        let sign = (x < 0.0).then(|| quote!(-));
        quote!(#sign ::core::primitive::f64::INFINITY)
    } else {
        signed(x.abs(), x.is_sign_negative())
    }
}

fn signed(magnitude: f64, negative: bool) -> TokenStream {
    let lit = Literal::f64_unsuffixed(magnitude);
    if negative { quote!(-#lit) } else { quote!(#lit) }
}

pub(super) fn floats(xs: &[f64]) -> TokenStream {
    let xs = xs.iter().map(|&x| float(x));
    quote!([#(#xs),*])
}

/// A dimension of the kernel table in the emitted module (its `NQ`, `NU` constants).
fn dim(d: Dim) -> TokenStream {
    match d {
        Dim::Nq => quote!(NQ),
        Dim::Nu => quote!(NU),
        Dim::Fixed(n) => {
            let n = Literal::usize_unsuffixed(n);
            quote!(#n)
        }
    }
}

/// The type of a kernel table output with entries of `element` (`Real`, `Lanes`, or `0.0`
/// for the zeros of that type): the shapes come from the table alone.
pub(super) fn output_type(output: Output, element: &TokenStream, quantities: &TokenStream) -> TokenStream {
    match output {
        Output::Vector(n) => {
            let n = dim(n);
            quote!([#element; #n])
        }
        Output::Matrix(r, c) => {
            let (r, c) = (dim(r), dim(c));
            quote!([[#element; #c]; #r])
        }
        Output::Pose => quote!(([#element; 3], [[#element; 3]; 3])),
        Output::Quantities => quantities.clone(),
    }
}
