//! Rust emission (the prost-build way: tokens with quote, checked by syn, formatted by
//! prettyplease). A model becomes one module file: constants, then the same kernels for
//! `f64` and for `f32` (each submodule fixes `type Real`), one function per row of the
//! kernel table (`skyarm_model::kernel_table`) on fixed-size arrays, `evaluate` sharing
//! trigonometry and common subexpressions across quantities. The code is straight-line: no
//! loops, no branches, no heap, no panics; indices are constants into fixed-size arrays,
//! checked at compile time.
//!
//! Functions longer than `max_lets` are split into parts that pass the values still needed
//! later through a scratch array on the caller's stack (rustc's debug info overflows near
//! 5,000 lets in one function, and long functions compile slowly).
//!
//! The files: `kernel.rs` (which kernels, from the table), `plan.rs` (lets, parts, slots),
//! `function.rs` (a kernel's functions from its plan), `render.rs` (nodes as tokens),
//! `batched.rs` (the batched module and its dispatch), `module.rs` (the items around).

mod batched;
mod function;
mod fused;
mod kernel;
mod module;
mod plan;
mod render;

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};
use skyarm_spec::Model;

use crate::derive::Derivation;
use plan::Plan;
use render::Mode;

/// Emission settings.
#[derive(Clone, Copy, Debug)]
pub struct EmitOptions {
    /// The longest straight-line function, in `let`s, before it is split into parts.
    pub max_lets: usize,
    /// Also the batched kernels (module `batched`, README "Batched kernels"): `L` states
    /// per call, for L = 4 and 8 (f64) and 8 and 16 (f32), each compiled for the baseline,
    /// AVX2 and AVX-512 (a build script sets it from its crate's `batched` feature: the
    /// firmware and the controller do not compile them).
    pub batched: bool,
    /// Also the fused kernels (module `fused`, README "Fused kernels"): the single-state
    /// kernels with fused multiply-adds, compiled for FMA (from the crate's `fused` feature).
    pub fused: bool,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions { max_lets: 1500, batched: false, fused: false }
    }
}

/// The module a spec becomes, as formatted Rust source.
pub fn emit_module(model: &Model, derivation: &Derivation, options: EmitOptions) -> String {
    let graph = &derivation.graph;
    let kernels = kernel::kernels(derivation);
    let functions = |k: &kernel::Kernel, mode| function::kernel_functions(k, &Plan::new(graph, k, options.max_lets, mode), mode);
    let items = kernels.iter().map(|k| functions(k, Mode::Single));
    let dynamics = match derivation.derivatives {
        Some(_) => {
            let kernels = module::forward_dynamics_tokens(model);
            quote!(#kernels ::skyarm_model::derivative_kernels!(some);)
        }
        None => quote!(::skyarm_model::derivative_kernels!(none);),
    };
    let single = quote! {
        use super::{NQ, NU};
        use ::skyarm_model::trig::Trig;
        /// Everything `evaluate` computes at one state.
        pub type Quantities = ::skyarm_model::Quantities<Real, NQ, NU>;
        #(#items)*
        #dynamics
    };
    // prettyplease prints a macro's body as raw tokens: the kernels are formatted as items
    // on their own and their text put where the markers stand.
    let (kernels_marker, batched_marker, fused_marker) =
        (format_ident!("__KERNELS__"), format_ident!("__BATCHED__"), format_ident!("__FUSED__"));
    let batched: Vec<&kernel::Kernel> = kernels.iter().filter(|k| k.batched).collect();
    let batched_module = options.batched.then(|| batched::batched_module(&batched, &batched_marker));
    let fused_module = options.fused.then(|| fused::fused_module(&fused_marker));
    let file: syn::File = syn::parse2(module::module_tokens(model, derivation, &kernels_marker, [batched_module, fused_module]))
        .expect("emitted code parses");
    let mut module = fill(prettyplease::unparse(&file), &kernels_marker, &macro_body(single, 8));
    if options.fused {
        // The table's rows only (`kernels` lists them first): the fused `Model` implements
        // `Kernels`, which has no derivatives.
        let items = kernels.iter().take(skyarm_model::kernel_table::KERNELS.len()).map(|k| functions(k, Mode::Fused));
        let body = quote! {
            use ::skyarm_model::trig::Trig;
            /// Everything `evaluate` computes at one state.
            pub type Quantities = ::skyarm_model::Quantities<Real, NQ, NU>;
            #(#items)*
        };
        module = fill(module, &fused_marker, &macro_body(body, 12));
    }
    if options.batched {
        let items = batched.iter().map(|k| functions(k, Mode::Batched));
        let register = batched::REAL.tokens();
        let body = quote! {
            use super::{Lanes, NQ, NU};
            use ::skyarm_model::trig::Trig;
            /// The lanes in the instruction set's registers.
            type Real = #register;
            /// What `evaluate_into` computes, in registers.
            type Quantities = ::skyarm_model::Quantities<Real, NQ, NU>;
            #(#items)*
        };
        let mut body = macro_body(body, 12);
        for m in [batched::ISA, batched::REAL] {
            body = body.replace(m.formatted, m.text);
        }
        module = fill(module, &batched_marker, &body);
    }
    format!("{}{}", module::header(model), module)
}

/// `module` with its one `marker` replaced by `text`.
fn fill(module: String, marker: &Ident, text: &str) -> String {
    let marker = marker.to_string();
    assert_eq!(module.matches(&marker).count(), 1, "one place for {marker} in the module");
    module.replacen(&marker, text, 1)
}

/// Items formatted for the inside of a macro, indented by `indent`.
fn macro_body(items: TokenStream, indent: usize) -> String {
    let file: syn::File = syn::parse2(items).expect("emitted kernels parse");
    let pad = " ".repeat(indent);
    let text = prettyplease::unparse(&file)
        .lines()
        .map(|l| if l.is_empty() { String::new() } else { format!("{pad}{l}") })
        .collect::<Vec<_>>()
        .join("\n");
    text.trim_start().to_string()
}
