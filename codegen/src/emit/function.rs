//! A kernel's functions from its plan: `NAME_into(inputs, out)` (with its parts when the
//! plan has several) and, for one state, the by-value wrapper `NAME(inputs) -> output`.
//! The single-state and the batched kernel share the part loop; they differ in what wraps a
//! body (the batched one loads its inputs into registers, runs in one `unsafe` block, and
//! carries the instruction set's attributes).

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use skyarm_model::kernel_table::Output;

use super::batched::ISA;
use super::kernel::{Inputs, Kernel, Shape};
use super::plan::Plan;
use super::render::{Mode, output_type};

/// How one mode writes a function around a body.
struct Frame {
    /// The lints every function allows.
    lints: TokenStream,
    /// The instruction set's attributes (batched kernels only).
    isa: TokenStream,
    /// The entry's parameters and the arguments of its calls to the parts.
    params: TokenStream,
    args: TokenStream,
    /// The parts' parameters.
    part_params: TokenStream,
    out_ty: TokenStream,
    /// The entry's first statements (loading the inputs).
    prologue: TokenStream,
    /// The scratch array's zero.
    zero: TokenStream,
    /// Writes the result into `out`.
    store: fn(TokenStream) -> TokenStream,
    /// Wraps a body (in `unsafe` for the batched kernels).
    wrap: fn(TokenStream) -> TokenStream,
    /// Link in a part's doc to the kernel.
    link: fn(&str) -> String,
}

fn single_frame(kernel: &Kernel, plan: &Plan, mode: Mode) -> Frame {
    let qd_unused = kernel.inputs == Inputs::State && !plan.reads_velocity;
    let (params, _) = entry_signature(kernel, qd_unused);
    Frame {
        lints: quote!(#[allow(clippy::all, unused_variables)]),
        isa: fused_isa(mode),
        params,
        args: kernel.inputs.args(),
        part_params: kernel.inputs.params(),
        out_ty: kernel.types().0,
        prologue: quote!(),
        zero: quote!(0.0),
        store: |value| quote!(*out = #value;),
        wrap: |body| body,
        link: |name| format!("[`{name}`]"),
    }
}

fn batched_frame(kernel: &Kernel) -> Frame {
    let out_ty = match kernel.shape {
        Shape::Table(Output::Quantities) => quote!(super::Quantities),
        Shape::Table(output) => output_type(output, &quote!(Lanes), &quote!(Quantities)),
        Shape::Aggregate(_) => panic!("{}: no batched aggregate", kernel.name),
    };
    let isa = ISA.tokens();
    let load = quote!(let q: [Real; NQ] = ::skyarm_model::simd::load(q););
    let (params, prologue, args, part_params) = match kernel.inputs {
        Inputs::Position => (quote!(q: &[Lanes; NQ]), load, quote!(&q), quote!(q: &[Real; NQ])),
        Inputs::State => (
            quote!(q: &[Lanes; NQ], qd: &[Lanes; NQ]),
            quote!(#load let qd: [Real; NQ] = ::skyarm_model::simd::load(qd);),
            quote!(&q, &qd),
            quote!(q: &[Real; NQ], qd: &[Real; NQ]),
        ),
        other => panic!("{}: no batched kernel of {other:?}", kernel.name),
    };
    Frame {
        lints: quote!(#[allow(clippy::all, unused_variables, unused_unsafe)]),
        isa,
        params,
        args,
        part_params,
        out_ty,
        prologue,
        zero: quote!(Real::splat(0.0)),
        store: |value| quote!(::skyarm_model::simd::store(out, #value);),
        wrap: |body| quote!(unsafe { #body }),
        link: |name| format!("`{name}`"),
    }
}

/// The fused kernels' target feature (none for the portable ones).
fn fused_isa(mode: Mode) -> TokenStream {
    match mode {
        Mode::Fused => quote!(#[target_feature(enable = "fma")]),
        _ => quote!(),
    }
}

/// The entry's parameters (`_qd` for a kernel of the state that does not read `qd`) and the
/// wrapper's arguments.
fn entry_signature(kernel: &Kernel, qd_unused: bool) -> (TokenStream, TokenStream) {
    if qd_unused { (quote!(q: &[Real; NQ], _qd: &[Real; NQ]), quote!(q, _qd)) } else { (kernel.inputs.params(), kernel.inputs.args()) }
}

/// `NAME_into` (and its parts) in `mode`; for one state also `NAME`.
pub(super) fn kernel_functions(kernel: &Kernel, plan: &Plan, mode: Mode) -> TokenStream {
    let frame = match mode {
        Mode::Single | Mode::Fused => single_frame(kernel, plan, mode),
        Mode::Batched => batched_frame(kernel),
    };
    let into_name = format_ident!("{}_into", kernel.name);
    let into_doc = match mode {
        Mode::Single | Mode::Fused => {
            format!(" [`{}`] written into `out` (no copy through the stack: what the slice and C interfaces call).", kernel.name)
        }
        Mode::Batched => format!(" `{}` on every lane, written into `out`.", kernel.name),
    };
    let Frame { lints, isa, params, prologue, out_ty, .. } = &frame;
    let entry = if plan.parts.len() == 1 {
        let (lines, store) = (plan.body(0), (frame.store)(plan.result(kernel, 0)));
        let body = (frame.wrap)(quote!(#prologue #(#lines)* #store));
        quote! {
            #[doc = #into_doc]
            #lints
            #isa
            pub fn #into_name(#params, out: &mut #out_ty) {
                #body
            }
        }
    } else {
        let (parts, calls) = parts(kernel, plan, &frame);
        let slots = Literal::usize_unsuffixed(plan.slots);
        let zero = &frame.zero;
        let store = (frame.store)(plan.result(kernel, plan.parts.len()));
        let body = (frame.wrap)(quote!(#prologue let mut scratch = [#zero; #slots]; #(#calls)* #store));
        quote! {
            #(#parts)*
            #[doc = #into_doc]
            #lints
            #isa
            pub fn #into_name(#params, out: &mut #out_ty) {
                #body
            }
        }
    };
    match mode {
        Mode::Single | Mode::Fused => {
            let wrapper = wrapper(kernel, plan, mode);
            quote!(#entry #wrapper)
        }
        Mode::Batched => entry,
    }
}

/// The part functions and the entry's calls of them.
fn parts(kernel: &Kernel, plan: &Plan, frame: &Frame) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let slots = Literal::usize_unsuffixed(plan.slots);
    let (lints, isa, part_params, args) = (&frame.lints, &frame.isa, &frame.part_params, &frame.args);
    (0..plan.parts.len())
        .map(|p| {
            let part_name = format_ident!("{}_part{}", kernel.name, p);
            let lines = plan.body(p);
            let body = (frame.wrap)(quote!(#(#lines)*));
            let doc = format!(" Part {} of {} of {}.", p + 1, plan.parts.len(), (frame.link)(kernel.name));
            let function = quote! {
                #[doc = #doc]
                #lints
                #[inline(never)]
                #isa
                fn #part_name(#part_params, scratch: &mut [Real; #slots]) {
                    #body
                }
            };
            (function, quote!(#part_name(#args, &mut scratch);))
        })
        .unzip()
}

/// `NAME(inputs) -> output`, the value `NAME_into` writes into zeros.
fn wrapper(kernel: &Kernel, plan: &Plan, mode: Mode) -> TokenStream {
    let qd_unused = kernel.inputs == Inputs::State && !plan.reads_velocity;
    let (params, call_args) = entry_signature(kernel, qd_unused);
    let (name, into_name) = (format_ident!("{}", kernel.name), format_ident!("{}_into", kernel.name));
    let doc = format!(" {}", kernel.doc);
    let (ret_ty, zeros) = kernel.types();
    let isa = fused_isa(mode);
    quote! {
        #[doc = #doc]
        #[inline]
        #isa
        pub fn #name(#params) -> #ret_ty {
            let mut out = #zeros;
            #into_name(#call_args, &mut out);
            out
        }
    }
}

impl Kernel<'_> {
    /// The single-state output type (`Real` entries) and its zeros.
    fn types(&self) -> (TokenStream, TokenStream) {
        match &self.shape {
            Shape::Table(output) => {
                (output_type(*output, &quote!(Real), &quote!(Quantities)), output_type(*output, &quote!(0.0), &quote!(Quantities::zeros())))
            }
            Shape::Aggregate(ty) => (quote!(#ty<Real, NQ>), quote!(#ty::zeros())),
        }
    }
}
