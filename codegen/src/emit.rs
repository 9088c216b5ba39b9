//! Rust emission (the prost-build way: tokens with quote, checked by syn, formatted by
//! prettyplease). A model becomes one module file: constants, then the same kernels for
//! `f64` and for `f32` (each submodule fixes `type Real`), one function per quantity on
//! fixed-size arrays and an all-in-one `evaluate` that shares trigonometry and common
//! subexpressions across quantities. The code is straight-line: no loops, no branches, no
//! heap, no panics; indices are constants into fixed-size arrays, checked at compile time.
//!
//! Functions longer than `max_lets` are split into parts that pass the values still needed
//! later through a scratch array on the caller's stack (rustc's debug info overflows near
//! 5,000 lets in one function, and long functions compile slowly).

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use skyarm_spec::Model;

use skyarm_model::Quantity as Kind;

use crate::derive::{Derivation, Quantity};
use crate::expr::{Graph, Id, Node};
use crate::stats::reachable;

/// Emission settings.
#[derive(Clone, Copy, Debug)]
pub struct EmitOptions {
    /// The longest straight-line function, in `let`s, before it is split into parts.
    pub max_lets: usize,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions { max_lets: 1500 }
    }
}

/// What a kernel reads.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Inputs {
    /// `q` only.
    Position,
    /// `q` and `qd`.
    State,
    /// `eta = [phi, theta, psi]` only (the allocation matrix).
    Attitude,
}

struct Kernel<'a> {
    name: &'a str,
    doc: String,
    inputs: Inputs,
    outputs: Vec<&'a Quantity>,
}

/// The module a spec becomes, as formatted Rust source.
pub fn emit_module(model: &Model, derivation: &Derivation, options: EmitOptions) -> String {
    let graph = &derivation.graph;
    let q = |kind: Kind| derivation.quantity(kind);
    let kernels = [
        (
            "mass_matrix",
            "The inertia matrix `M(q)` (eq. 1), `nq x nq`, symmetric positive definite.",
            Inputs::Position,
            vec![q(Kind::MassMatrix)],
        ),
        ("coriolis", "Coriolis and centrifugal forces `c(q, qd) = C(q, qd) qd` (eq. 1).", Inputs::State, vec![q(Kind::Coriolis)]),
        ("gravity", "Gravity `g(q) = dV/dq` (eq. 1): at rest with no input, `qdd = -M^-1 g`.", Inputs::Position, vec![q(Kind::Gravity)]),
        (
            "nonlinear_effects",
            "The bias of eq. (8), `c(q, qd) + g(q)`, in one pass.",
            Inputs::State,
            vec![&derivation.fused_nonlinear_effects],
        ),
        (
            "jacobian",
            "The geometric end-effector Jacobian `J(q)` (eq. 9), `6 x nq`: `[p_e_dot; omega_e] = J qd`, in W.",
            Inputs::Position,
            vec![q(Kind::Jacobian)],
        ),
        ("jacobian_dot", "`Jdot(q, qd)`, the time derivative of `J`, `6 x nq`.", Inputs::State, vec![q(Kind::JacobianDot)]),
        (
            "allocation",
            "The allocation matrix `G_w(eta)` (eq. 6), `6 x nu`: the base's generalized forces are `G_w u`.",
            Inputs::Attitude,
            vec![q(Kind::Allocation)],
        ),
        (
            "end_effector",
            "The end-effector pose: position `p_e` in W and rotation `R_e` (rows).",
            Inputs::Position,
            vec![q(Kind::Position), q(Kind::Rotation)],
        ),
    ];
    let mut items = Vec::new();
    for (name, doc, inputs, outputs) in kernels {
        items.push(emit_kernel(graph, &Kernel { name, doc: doc.to_string(), inputs, outputs }, options));
    }
    let all: Vec<&Quantity> = derivation.quantities.iter().collect();
    let evaluate = Kernel {
        name: "evaluate",
        doc: "Every quantity at one state, sharing trigonometry and common subexpressions.".into(),
        inputs: Inputs::State,
        outputs: all,
    };
    items.push(emit_kernel(graph, &evaluate, options));
    let kernels = quote! {
        use super::{NQ, NU};
        use ::skyarm_model::trig::Trig;
        /// Everything `evaluate` computes at one state.
        pub type Quantities = ::skyarm_model::Quantities<Real, NQ, NU>;
        #(#items)*
    };
    let body: syn::File = syn::parse2(kernels).expect("emitted kernels parse");
    let file: syn::File = syn::parse2(module_tokens(model, derivation)).expect("emitted code parses");
    // prettyplease prints a macro's body as raw tokens: format the kernels as items and put
    // the text inside the macro.
    let body = prettyplease::unparse(&body)
        .lines()
        .map(|l| if l.is_empty() { String::new() } else { format!("        {l}") })
        .collect::<Vec<_>>()
        .join("\n");
    let module = prettyplease::unparse(&file);
    assert!(module.contains("__KERNELS__"), "the kernels' place in the module");
    format!("{}{}", header(model), module.replacen("__KERNELS__", body.trim_start(), 1))
}

fn header(model: &Model) -> String {
    format!(
        "// @generated by skyarm-codegen from {} (spec hash {:016x}). Do not edit: change the\n\
         // spec and rebuild. Coordinates q = [x, y, z, phi, theta, psi, q_1 .. q_n] (docs/spec.md);\n\
         // matrices are arrays of rows.\n",
        std::path::Path::new(&model.source).file_name().map_or(model.source.clone(), |f| f.to_string_lossy().into_owned()),
        model.hash
    )
}

fn module_tokens(model: &Model, derivation: &Derivation) -> TokenStream {
    let name = model.name.as_str();
    let (nq, nu, n_joints) =
        (Literal::usize_unsuffixed(derivation.nq), Literal::usize_unsuffixed(derivation.nu), Literal::usize_unsuffixed(derivation.nq - 6));
    let hash = syn::LitInt::new(&format!("0x{:016x}", model.hash), proc_macro2::Span::call_site());
    let spec_text = model.text.as_str();
    let parameters = parameters_tokens(model);
    quote! {
        /// The model's name in its spec.
        pub const NAME: &str = #name;
        /// Generalized coordinates: 6 for the base, then the arm joints.
        pub const NQ: usize = #nq;
        /// Arm joints.
        pub const N_JOINTS: usize = #n_joints;
        /// Rotors.
        pub const NU: usize = #nu;
        /// FNV-1a 64 of the spec's text.
        pub const SPEC_HASH: u64 = #hash;
        /// The spec's text, so that a binary rebuilds the model without the file.
        pub const SPEC: &str = #spec_text;
        /// The constants a controller reads (docs/spec.md).
        pub const PARAMETERS: ::skyarm_model::Parameters<NQ, NU> = #parameters;

        /// The kernels, written once: the float literals are untyped, so one body serves
        /// both precisions, each module fixing `Real`.
        macro_rules! kernels {
            () => {
                __KERNELS__
            };
        }

        /// The kernels in double precision.
        pub mod f64 {
            pub type Real = f64;
            kernels!();
        }

        /// The same kernels in single precision.
        pub mod f32 {
            pub type Real = f32;
            kernels!();
        }

        ::skyarm_model::compiled_model!();
    }
}

/// A float literal that reads back as `x` (infinities as constants).
fn float(x: f64) -> TokenStream {
    if x.is_infinite() {
        let sign = (x < 0.0).then(|| quote!(-));
        quote!(#sign ::core::primitive::f64::INFINITY)
    } else {
        let l = Literal::f64_unsuffixed(x.abs());
        if x.is_sign_negative() { quote!(-#l) } else { quote!(#l) }
    }
}

fn floats(xs: &[f64]) -> TokenStream {
    let xs = xs.iter().map(|&x| float(x));
    quote!([#(#xs),*])
}

/// `skyarm_model::Parameters` of `model`, as a constant expression.
fn parameters_tokens(model: &Model) -> TokenStream {
    let gravity = floats(&model.gravity.0);
    let (base_mass, total_mass) = (float(model.base_mass), float(model.total_mass()));
    let damping = floats(&model.damping());
    let limits = (0..model.nq()).map(|k| match k.checked_sub(6).and_then(|i| model.joints[i].limits) {
        Some(l) => {
            let l = floats(&l);
            quote!(Some(#l))
        }
        None => quote!(None),
    });
    let (k_f, k_d, u_min, u_max) = (float(model.k_f), float(model.k_d), float(model.u_min), float(model.u_max));
    let positions = model.rotors.iter().map(|r| floats(&r.position.0));
    let axes = model.rotors.iter().map(|r| floats(&r.axis.0));
    let spins = floats(&model.rotors.iter().map(|r| r.spin).collect::<Vec<_>>());
    quote! {
        ::skyarm_model::Parameters {
            gravity: #gravity,
            base_mass: #base_mass,
            total_mass: #total_mass,
            damping: #damping,
            limits: [#(#limits),*],
            k_f: #k_f,
            k_d: #k_d,
            u_min: #u_min,
            u_max: #u_max,
            rotor_positions: [#(#positions),*],
            rotor_axes: [#(#axes),*],
            rotor_spins: #spins,
        }
    }
}

/// Names and renders nodes of one kernel.
struct Renderer<'g> {
    graph: &'g Graph,
    inputs: Inputs,
    /// `Some(k)`: the value lives in scratch slot `k` when read from another part.
    slot: Vec<Option<usize>>,
    /// Which part computes each node.
    part_of: Vec<usize>,
}

impl Renderer<'_> {
    fn coordinate(&self, k: u16) -> TokenStream {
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

    fn variable(id: Id) -> Ident {
        format_ident!("v{}", id.0)
    }

    fn trig_names(k: u16) -> (Ident, Ident) {
        (format_ident!("sin_q{}", k), format_ident!("cos_q{}", k))
    }

    /// A node used as an operand inside part `part`.
    fn operand(&self, id: Id, part: usize) -> TokenStream {
        let node = self.graph.node(id);
        match node {
            Node::Const(bits) => literal(f64::from_bits(bits)),
            Node::Coordinate(k) => self.coordinate(k),
            Node::Velocity(k) => {
                let i = Literal::usize_unsuffixed(k as usize);
                quote!(qd[#i])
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

    /// The right-hand side of the `let` for an `Add` or `Mul` node.
    fn expression(&self, id: Id, part: usize) -> TokenStream {
        match self.graph.node(id) {
            Node::Add(a, b) => {
                let negated = |x: Id| match self.graph.node(x) {
                    Node::Neg(y) => Some(self.operand(y, part)),
                    Node::Const(bits) if f64::from_bits(bits) < 0.0 => Some(literal(-f64::from_bits(bits))),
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
}

fn literal(v: f64) -> TokenStream {
    let lit = Literal::f64_unsuffixed(v.abs());
    if v < 0.0 { quote!(-#lit) } else { quote!(#lit) }
}

/// The output expression of a kernel's return value.
fn output_value(quantity: &Quantity, renderer: &Renderer, part: usize) -> TokenStream {
    let value = |id: Id| renderer.operand(id, part);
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

/// The array type of a quantity.
/// The array type of a quantity, its sizes spelled `NQ` and `NU` where they are the model's:
/// the shape comes from the one list (`skyarm_model::Quantity::shape`), probed with two sizes
/// no fixed dimension has.
fn return_type(q: &Quantity) -> TokenStream {
    const NQ_PROBE: usize = 1 << 20;
    const NU_PROBE: usize = 1 << 21;
    let size = |d: usize| -> TokenStream {
        match d {
            NQ_PROBE => quote!(NQ),
            NU_PROBE => quote!(NU),
            n => {
                let n = Literal::usize_unsuffixed(n);
                quote!(#n)
            }
        }
    };
    let (rows, cols) = q.kind.shape(NQ_PROBE, NU_PROBE);
    let r = size(rows);
    if cols == 1 {
        quote!([Real; #r])
    } else {
        let c = size(cols);
        quote!([[Real; #c]; #r])
    }
}

/// Zeros of [`return_type`]'s type (the wrapper's initial value before `_into` fills it).
fn zero_value(q: &Quantity) -> TokenStream {
    let ty = return_type(q);
    // `[Real; r]` -> `[0.0; r]`, `[[Real; c]; r]` -> `[[0.0; c]; r]`.
    let text = ty.to_string().replace("Real", "0.0");
    text.parse().expect("a zero array parses")
}

fn emit_kernel(graph: &Graph, kernel: &Kernel, options: EmitOptions) -> TokenStream {
    let roots: Vec<Id> = kernel.outputs.iter().flat_map(|q| q.entries.iter().copied()).collect();
    let lets: Vec<Id> = reachable(graph, &roots)
        .into_iter()
        .filter(|&id| matches!(graph.node(id), Node::Add(..) | Node::Mul(..) | Node::Sin(_) | Node::Cos(_)))
        .collect();
    // Every sine and cosine first (they read only coordinates), so that one batched call
    // computes them side by side, in vector registers.
    let is_trig = |id: &Id| matches!(graph.node(*id), Node::Sin(_) | Node::Cos(_));
    let lets: Vec<Id> = lets.iter().copied().filter(is_trig).chain(lets.iter().copied().filter(|id| !is_trig(id))).collect();
    let parts: Vec<&[Id]> = if lets.len() <= options.max_lets { vec![&lets[..]] } else { lets.chunks(options.max_lets).collect() };
    let mut part_of = vec![usize::MAX; graph.len()];
    for (p, ids) in parts.iter().enumerate() {
        for id in *ids {
            part_of[id.0 as usize] = p;
        }
    }
    let single = parts.len() == 1;
    // Slots: values read by a later part, and every output when there are parts.
    let mut slot = vec![None; graph.len()];
    let mut slots = 0;
    let mut give_slot = |id: Id, slot: &mut Vec<Option<usize>>| {
        if part_of[id.0 as usize] != usize::MAX && slot[id.0 as usize].is_none() {
            slot[id.0 as usize] = Some(slots);
            slots += 1;
        }
    };
    if !single {
        for &id in &lets {
            let p = part_of[id.0 as usize];
            for child in children(graph, id) {
                let c = through_negation(graph, child);
                if part_of[c.0 as usize] != usize::MAX && part_of[c.0 as usize] != p {
                    give_slot(c, &mut slot);
                }
            }
        }
        for &r in &roots {
            give_slot(through_negation(graph, r), &mut slot);
        }
    }
    let renderer = Renderer { graph, inputs: kernel.inputs, slot, part_of: part_of.clone() };
    let params = match kernel.inputs {
        Inputs::Position => quote!(q: &[Real; NQ]),
        Inputs::State => quote!(q: &[Real; NQ], qd: &[Real; NQ]),
        Inputs::Attitude => quote!(eta: &[Real; 3]),
    };
    let qd_unused =
        kernel.inputs == Inputs::State && !reachable(graph, &roots).iter().any(|&id| matches!(graph.node(id), Node::Velocity(_)));
    let params = if qd_unused { quote!(q: &[Real; NQ], _qd: &[Real; NQ]) } else { params };
    let name = format_ident!("{}", kernel.name);
    let doc = format!(" {}", kernel.doc);
    let ret_ty = match kernel.outputs.as_slice() {
        [one] => return_type(one),
        [position, rotation] => {
            let (p, r) = (return_type(position), return_type(rotation));
            quote!((#p, #r))
        }
        _ => quote!(Quantities),
    };
    let zero = match kernel.outputs.as_slice() {
        [one] => zero_value(one),
        [position, rotation] => {
            let (p, r) = (zero_value(position), zero_value(rotation));
            quote!((#p, #r))
        }
        _ => quote!(Quantities::zeros()),
    };
    let into_name = format_ident!("{}_into", kernel.name);
    let into_doc = format!(" [`{}`] written into `out` (no copy through the stack: what the slice and C interfaces call).", kernel.name);
    let call_args = match (kernel.inputs, qd_unused) {
        (Inputs::Position, _) => quote!(q),
        (Inputs::State, false) => quote!(q, qd),
        (Inputs::State, true) => quote!(q, _qd),
        (Inputs::Attitude, _) => quote!(eta),
    };
    let wrapper = quote! {
        #[doc = #doc]
        #[inline]
        pub fn #name(#params) -> #ret_ty {
            let mut out = #zero;
            #into_name(#call_args, &mut out);
            out
        }
    };
    let last = parts.len() - 1;
    let result = |part: usize| -> TokenStream {
        let values: Vec<TokenStream> = kernel.outputs.iter().map(|q| output_value(q, &renderer, part)).collect();
        if kernel.outputs.len() == 1 {
            values[0].clone()
        } else if kernel.outputs.len() == 2 {
            let (p, r) = (&values[0], &values[1]);
            quote!((#p, #r))
        } else {
            let fields = kernel.outputs.iter().map(|q| format_ident!("{}", q.name));
            quote!(Quantities { #(#fields: #values),* })
        }
    };
    let body_of = |p: usize, ids: &[Id]| -> Vec<TokenStream> {
        let mut lines = Vec::new();
        for &id in ids {
            match graph.node(id) {
                Node::Sin(_) | Node::Cos(_) => {
                    // One call for every angle of this part, at its first sine or cosine.
                    if ids.iter().find(|o| is_trig(o)) != Some(&id) {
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
                        if let (Node::Sin(k) | Node::Cos(k), Some(slot)) = (graph.node(o), renderer.slot[o.0 as usize]) {
                            let (sin, cos) = Renderer::trig_names(k);
                            let v = if matches!(graph.node(o), Node::Sin(_)) { sin } else { cos };
                            let slot = Literal::usize_unsuffixed(slot);
                            lines.push(quote!(scratch[#slot] = #v;));
                        }
                    }
                }
                _ => {
                    let v = Renderer::variable(id);
                    let e = renderer.expression(id, p);
                    lines.push(quote!(let #v = #e;));
                    if let Some(slot) = renderer.slot[id.0 as usize] {
                        let slot = Literal::usize_unsuffixed(slot);
                        lines.push(quote!(scratch[#slot] = #v;));
                    }
                }
            }
        }
        lines
    };
    if single {
        let lines = body_of(0, &lets);
        let value = result(0);
        return quote! {
            #[doc = #into_doc]
            #[allow(clippy::all, unused_variables)]
            pub fn #into_name(#params, out: &mut #ret_ty) {
                #(#lines)*
                *out = #value;
            }
            #wrapper
        };
    }
    let mut part_fns = Vec::new();
    let mut calls = Vec::new();
    let args = match kernel.inputs {
        Inputs::Position => quote!(q),
        Inputs::State => quote!(q, qd),
        Inputs::Attitude => quote!(eta),
    };
    let part_params = match kernel.inputs {
        Inputs::Position => quote!(q: &[Real; NQ]),
        Inputs::State => quote!(q: &[Real; NQ], qd: &[Real; NQ]),
        Inputs::Attitude => quote!(eta: &[Real; 3]),
    };
    let slots_lit = Literal::usize_unsuffixed(slots);
    for (p, ids) in parts.iter().enumerate() {
        let part_name = format_ident!("{}_part{}", kernel.name, p);
        let lines = body_of(p, ids);
        let doc = format!(" Part {} of {} of [`{}`].", p + 1, parts.len(), kernel.name);
        part_fns.push(quote! {
            #[doc = #doc]
            #[allow(clippy::all, unused_variables)]
            #[inline(never)]
            fn #part_name(#part_params, scratch: &mut [Real; #slots_lit]) {
                #(#lines)*
            }
        });
        calls.push(quote!(#part_name(#args, &mut scratch);));
    }
    // Outputs read from scratch: render them as from a part that owns nothing.
    let value = result(last + 1);
    quote! {
        #(#part_fns)*
        #[doc = #into_doc]
        #[allow(clippy::all, unused_variables)]
        pub fn #into_name(#params, out: &mut #ret_ty) {
            let mut scratch = [0.0; #slots_lit];
            #(#calls)*
            *out = #value;
        }
        #wrapper
    }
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
