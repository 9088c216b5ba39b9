//! The module `batched`: the batched kernels written once (a macro of the instruction set's
//! register type and target features), instantiated per width and per instruction set, with
//! entry points that dispatch on the `Simd` the caller holds (README, "Batched kernels").

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use skyarm_model::kernel_table::Output;

use super::kernel::{Inputs, Kernel, Shape};
use super::render::output_type;

/// A metavariable of the `batched_kernels!` macro in the kernels' tokens: syn parses and
/// prettyplease formats the bodies as plain Rust with a stand-in identifier, and
/// `emit_module` replaces the stand-in's formatted text by the metavariable's.
pub(super) struct Metavariable {
    /// The identifier the tokens carry.
    pub stand_in: &'static str,
    /// How the stand-in reads in the formatted text (an attribute: `#[__isa]`).
    pub formatted: &'static str,
    /// What the formatted text gets instead.
    pub text: &'static str,
}

impl Metavariable {
    /// The stand-in as tokens: an attribute, or a type.
    pub fn tokens(&self) -> TokenStream {
        let name = format_ident!("{}", self.stand_in);
        if self.formatted.starts_with('#') { quote!(#[#name]) } else { quote!(#name) }
    }
}

/// The instruction set's target features, one attribute per function.
pub(super) const ISA: Metavariable = Metavariable { stand_in: "__isa", formatted: "#[__isa]", text: "$(#[$isa])*" };
/// The instruction set's register type.
pub(super) const REAL: Metavariable = Metavariable { stand_in: "__Real", formatted: "__Real", text: "$real" };

/// A batched width: its module, scalar and lanes, and the registers that hold its lanes
/// on the x86-64 baseline (SSE2), with AVX2 and with AVX-512F (register type, how many;
/// `None` for AVX-512 where its registers are no wider than AVX2's: that CPU runs the AVX2
/// variant, and the width compiles one variant fewer).
struct Width {
    name: &'static str,
    scalar: &'static str,
    lanes: usize,
    baseline: (&'static str, usize),
    avx2: (&'static str, usize),
    avx512: Option<(&'static str, usize)>,
}

const WIDTHS: [Width; 4] = [
    Width { name: "f64x4", scalar: "f64", lanes: 4, baseline: ("__m128d", 2), avx2: ("__m256d", 1), avx512: None },
    Width { name: "f64x8", scalar: "f64", lanes: 8, baseline: ("__m128d", 4), avx2: ("__m256d", 2), avx512: Some(("__m512d", 1)) },
    Width { name: "f32x8", scalar: "f32", lanes: 8, baseline: ("__m128", 2), avx2: ("__m256", 1), avx512: None },
    Width { name: "f32x16", scalar: "f32", lanes: 16, baseline: ("__m128", 4), avx2: ("__m256", 2), avx512: Some(("__m512", 1)) },
];

/// The batched entry points of one width: each calls the variant compiled for the
/// instruction set its `Simd` proves.
fn dispatch(kernels: &[&Kernel], avx512: bool) -> TokenStream {
    let wide = if avx512 { quote!(avx512) } else { quote!(avx2) };
    let entries = kernels.iter().map(|k| {
        let name = format_ident!("{}_into", k.name);
        let (params, args) = match k.inputs {
            Inputs::Position => (quote!(q: &[Lanes; NQ]), quote!(q)),
            _ => (quote!(q: &[Lanes; NQ], qd: &[Lanes; NQ]), quote!(q, qd)),
        };
        let ty = match k.shape {
            Shape::Table(output) => output_type(output, &quote!(Lanes), &quote!(Quantities)),
            Shape::Aggregate(_) => panic!("{}: no batched aggregate", k.name),
        };
        let doc = format!(
            " `{}` at `LANES` states (lane `l` of every input and output is state `l`), by the variant for the instruction set `simd` proves this CPU runs (its proof is what makes the call sound).",
            k.name
        );
        quote! {
            #[doc = #doc]
            #[inline]
            pub fn #name(simd: ::skyarm_model::Simd, #params, out: &mut #ty) {
                match simd.isa() {
                    // SAFETY: a `Simd` of this level proves the CPU has its features.
                    #[cfg(target_arch = "x86_64")]
                    ::skyarm_model::Isa::Avx512 => unsafe { #wide::#name(#args, out) },
                    #[cfg(target_arch = "x86_64")]
                    ::skyarm_model::Isa::Avx2 => unsafe { avx2::#name(#args, out) },
                    #[allow(unreachable_patterns)]
                    _ => baseline::#name(#args, out),
                }
            }
        }
    });
    quote!(#(#entries)*)
}

/// The module `batched` around the macro whose body is `body_marker` (the formatted batched
/// kernels go there).
pub(super) fn batched_module(kernels: &[&Kernel], body_marker: &proc_macro2::Ident) -> TokenStream {
    assert!(kernels.iter().all(|k| !matches!(k.shape, Shape::Table(Output::Pose))), "no batched pose");
    let widths = WIDTHS.iter().map(|w| {
        let (name, scalar, lanes) = (format_ident!("{}", w.name), format_ident!("{}", w.scalar), Literal::usize_unsuffixed(w.lanes));
        let doc = format!(" `{scalar}` kernels on {lanes} states per call.");
        let wide = |(register, k): (&str, usize)| {
            let (register, k) = (format_ident!("{register}"), Literal::usize_unsuffixed(k));
            quote!(::skyarm_model::simd::Wide<::core::arch::x86_64::#register, #k>)
        };
        let (baseline, avx2) = (wide(w.baseline), wide(w.avx2));
        let avx512 = w.avx512.map(|r| {
            let r = wide(r);
            quote! {
                #[cfg(target_arch = "x86_64")]
                mod avx512 {
                    batched_kernels!(#r; #[target_feature(enable = "avx512f")]);
                }
            }
        });
        let portable = Literal::usize_unsuffixed(w.lanes);
        let dispatch = dispatch(kernels, w.avx512.is_some());
        quote! {
            #[doc = #doc]
            pub mod #name {
                use super::{NQ, NU};
                /// States per call.
                pub const LANES: usize = #lanes;
                /// One value per state.
                pub type Lanes = ::skyarm_model::Lanes<::core::primitive::#scalar, LANES>;
                /// Everything `evaluate_into` computes at `LANES` states.
                pub type Quantities = ::skyarm_model::Quantities<Lanes, NQ, NU>;
                #[cfg(target_arch = "x86_64")]
                mod baseline {
                    batched_kernels!(#baseline;);
                }
                #[cfg(not(target_arch = "x86_64"))]
                mod baseline {
                    batched_kernels!(::skyarm_model::simd::Wide<::core::primitive::#scalar, #portable>;);
                }
                #[cfg(target_arch = "x86_64")]
                mod avx2 {
                    batched_kernels!(#avx2; #[target_feature(enable = "avx2,fma")]);
                }
                #avx512
                #dispatch
            }
        }
    });
    quote! {
        /// The batched kernels (README, "Batched kernels"): `LANES` states per call, structure
        /// of arrays, bit for bit the single-state kernels on each lane.
        pub mod batched {
            use super::{NQ, NU};
            /// The kernels written once, compiled per instruction set (`$real`: its registers,
            /// `$isa`: its target features).
            macro_rules! batched_kernels {
                ($real:ty; $(#[$isa:meta])*) => {
                    #body_marker
                };
            }
            #(#widths)*
        }
    }
}
