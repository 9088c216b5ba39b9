//! The module `fused`: the single-state kernels again, each sum with a product for an operand
//! contracted into one fused multiply-add and every function compiled for FMA (README,
//! "Fused kernels"). Its `f64` and `f32` have the portable modules' functions, each calling
//! the fused kernel where the CPU has FMA and the portable one elsewhere; its `Model` is this
//! model's with them. x86-64 only.

use proc_macro2::{Ident, TokenStream};
use quote::quote;

/// The module around the macro whose body is `body_marker` (the formatted fused kernels go
/// there).
pub(super) fn fused_module(body_marker: &Ident) -> TokenStream {
    let precision = |p: Ident| {
        let doc = format!(" The kernels in `{p}`: the fused ones where the CPU has FMA, the portable ones elsewhere.");
        quote! {
            #[doc = #doc]
            pub mod #p {
                use super::{NQ, NU};
                pub type Real = #p;
                /// The fused kernels proper. Safety: each needs a CPU with FMA (the one
                /// contract of them all, said here once).
                pub mod fma {
                    #![allow(clippy::missing_safety_doc)]
                    use super::{NQ, NU, Real};
                    use ::skyarm_model::fused::#p::mul_add;
                    fused_kernels!();
                }
                ::skyarm_model::for_each_kernel!(@crate fused_dispatch(#p));
            }
        }
    };
    let (f64, f32) = (precision(quote::format_ident!("f64")), precision(quote::format_ident!("f32")));
    quote! {
        /// The kernels with fused multiply-adds (README, "Fused kernels"): `fused::Model` is
        /// this model's `Model` with them where the CPU has FMA.
        #[cfg(target_arch = "x86_64")]
        pub mod fused {
            pub use super::{NQ, NU};

            /// The fused kernels, written once for both precisions.
            macro_rules! fused_kernels {
                () => {
                    #body_marker
                };
            }

            #f64
            #f32

            ::skyarm_model::fused_model!();
        }
    }
}
