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
    /// Also the batched kernels (module `batched`, README "Batched kernels"): `L` states
    /// per call, for L = 4 and 8 (f64) and 8 and 16 (f32), each compiled for the baseline,
    /// AVX2 and AVX-512 (a build script sets it from its crate's `batched` feature: the
    /// firmware and the controller do not compile them).
    pub batched: bool,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions { max_lets: 1500, batched: false }
    }
}

/// The kernels with a batched version (each a subset of `evaluate`'s work).
const BATCHED: [&str; 4] = ["evaluate", "mass_matrix", "nonlinear_effects", "jacobian"];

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

/// How a kernel's body is written.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// On one state, `Real` a float.
    Single,
    /// On `Real = Lanes<_, L>`: constants splatted, the instruction set's attributes (a
    /// placeholder, replaced by the macro's `$isa` after formatting) on every function.
    Batched,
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
    /// `q`, `qd` and `qdd` (the inverse dynamics' derivatives).
    Accelerated,
}

impl Inputs {
    /// A single-state kernel's parameters.
    fn params(self) -> TokenStream {
        match self {
            Inputs::Position => quote!(q: &[Real; NQ]),
            Inputs::State => quote!(q: &[Real; NQ], qd: &[Real; NQ]),
            Inputs::Attitude => quote!(eta: &[Real; 3]),
            Inputs::Accelerated => quote!(q: &[Real; NQ], qd: &[Real; NQ], qdd: &[Real; NQ]),
        }
    }

    /// The same as arguments.
    fn args(self) -> TokenStream {
        match self {
            Inputs::Position => quote!(q),
            Inputs::State => quote!(q, qd),
            Inputs::Attitude => quote!(eta),
            Inputs::Accelerated => quote!(q, qd, qdd),
        }
    }
}

struct Kernel<'a> {
    name: &'a str,
    doc: String,
    inputs: Inputs,
    outputs: Vec<&'a Quantity>,
    /// The struct several outputs are returned in (its fields named as the quantities),
    /// `None` for one output, a pair or `Quantities`.
    aggregate: Option<TokenStream>,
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
    let mut kernels: Vec<Kernel> = kernels
        .into_iter()
        .map(|(name, doc, inputs, outputs)| Kernel { name, doc: doc.to_string(), inputs, outputs, aggregate: None })
        .collect();
    kernels.push(Kernel {
        name: "evaluate",
        doc: "Every quantity at one state, sharing trigonometry and common subexpressions.".into(),
        inputs: Inputs::State,
        outputs: derivation.quantities.iter().collect(),
        aggregate: None,
    });
    if let Some(d) = &derivation.derivatives {
        kernels.push(Kernel {
            name: "rnea_derivatives",
            doc: "The partials of the inverse dynamics `tau = M(q) qdd + c(q, qd) + g(q) + D qd` at `(q, qd, qdd)`: `dtau_dq[i][k] = d tau_i / d q_k`, `dtau_dqd[i][k] = d tau_i / d qd_k` (docs/spec.md, \"Derivatives\").".into(),
            inputs: Inputs::Accelerated,
            outputs: vec![&d.dtau_dq, &d.dtau_dqd],
            aggregate: Some(quote!(::skyarm_model::derivatives::InverseDynamicsDerivatives)),
        });
        kernels.push(Kernel {
            name: "allocation_derivative",
            doc: "`dG_w / d eta_j` for `j = phi, theta, psi`, stacked: row `6 j + r` is row `r` of `dG_w / d eta_j`.".into(),
            inputs: Inputs::Attitude,
            outputs: vec![&d.allocation],
            aggregate: None,
        });
    }
    let items = kernels.iter().map(|k| emit_kernel(graph, k, options, Mode::Single));
    let dynamics = match derivation.derivatives {
        Some(_) => {
            let kernels = forward_dynamics_tokens(model);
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
    let batched: Vec<&Kernel> =
        BATCHED.iter().map(|n| kernels.iter().find(|k| k.name == *n).expect("a batched kernel is a kernel")).collect();
    let items = batched.iter().map(|k| emit_kernel(graph, k, options, Mode::Batched));
    let batched_body = quote! {
        use super::{Lanes, NQ, NU};
        use ::skyarm_model::trig::Trig;
        /// The lanes in the instruction set's registers.
        type Real = __Real;
        /// What `evaluate_into` computes, in registers.
        type Quantities = ::skyarm_model::Quantities<Real, NQ, NU>;
        #(#items)*
    };
    let file: syn::File =
        syn::parse2(module_tokens(model, derivation, options.batched.then(|| batched.clone()))).expect("emitted code parses");
    let module = prettyplease::unparse(&file);
    assert!(module.contains("__KERNELS__"), "the kernels' place in the module");
    let mut module = module.replacen("__KERNELS__", &macro_body(single, 8), 1);
    if options.batched {
        assert!(module.contains("__BATCHED__"), "the batched kernels' place in the module");
        let body = macro_body(batched_body, 12).replace("#[__isa]", "$(#[$isa])*").replace("__Real", "$real");
        module = module.replacen("__BATCHED__", &body, 1);
    }
    format!("{}{}", header(model), module)
}

/// The forward dynamics' derivatives and the linearization: the closed-form kernels of one
/// state assembled by `skyarm_model::derivatives` (a Cholesky of `M` and products).
fn forward_dynamics_tokens(model: &Model) -> TokenStream {
    let damping = floats(&model.damping());
    quote! {
        /// The viscous damping `D` (diagonal), per coordinate.
        const DAMPING: [Real; NQ] = #damping;

        /// `qdd = M^-1 (B(q) w - c - g - D qd)` at `(q, qd, w)`, `w = [u; tau_m]`, and its
        /// partials `dqdd_dq` (with the turn of the thrust with the attitude), `dqdd_dqd`,
        /// `dqdd_dw` (docs/spec.md, "Derivatives"). `false` when `M` is not positive definite.
        pub fn forward_dynamics_derivatives_into(
            q: &[Real; NQ],
            qd: &[Real; NQ],
            w: &[Real; super::NW],
            out: &mut ::skyarm_model::derivatives::ForwardDynamicsDerivatives<Real, NQ, { super::NW }>,
        ) -> bool {
            let eta = [q[3], q[4], q[5]];
            let mut m = [[0.0; NQ]; NQ];
            mass_matrix_into(q, &mut m);
            let mut nle = [0.0; NQ];
            nonlinear_effects_into(q, qd, &mut nle);
            let mut gw = [[0.0; NU]; 6];
            allocation_into(&eta, &mut gw);
            let mut dgw = [[0.0; NU]; 18];
            allocation_derivative_into(&eta, &mut dgw);
            let terms = ::skyarm_model::derivatives::DynamicsTerms {
                mass_matrix: &m,
                nonlinear_effects: &nle,
                damping: &DAMPING,
                qd,
                allocation: &gw,
                allocation_derivative: &dgw,
            };
            ::skyarm_model::derivatives::forward_dynamics_derivatives(&terms, w, |qdd, d| rnea_derivatives_into(q, qd, qdd, d), out)
        }

        /// [`forward_dynamics_derivatives_into`] by value; `None` when `M` is not positive definite.
        #[inline]
        pub fn forward_dynamics_derivatives(
            q: &[Real; NQ],
            qd: &[Real; NQ],
            w: &[Real; super::NW],
        ) -> Option<::skyarm_model::derivatives::ForwardDynamicsDerivatives<Real, NQ, { super::NW }>> {
            let mut out = ::skyarm_model::derivatives::ForwardDynamicsDerivatives::zeros();
            forward_dynamics_derivatives_into(q, qd, w, &mut out).then_some(out)
        }

        /// `xdot = A x + B w` about `(q, qd, w)` in continuous time, `x = [q; qd]`
        /// (`skyarm_model::derivatives::discretize` for a step). `false` when `M` is not
        /// positive definite.
        pub fn linearize_into(
            q: &[Real; NQ],
            qd: &[Real; NQ],
            w: &[Real; super::NW],
            out: &mut ::skyarm_model::derivatives::Linearization<Real, { super::NX }, { super::NW }>,
        ) -> bool {
            let mut f = ::skyarm_model::derivatives::ForwardDynamicsDerivatives::zeros();
            if !forward_dynamics_derivatives_into(q, qd, w, &mut f) {
                return false;
            }
            ::skyarm_model::derivatives::linearization(&f, out);
            true
        }

        /// [`linearize_into`] by value.
        #[inline]
        pub fn linearize(
            q: &[Real; NQ],
            qd: &[Real; NQ],
            w: &[Real; super::NW],
        ) -> Option<::skyarm_model::derivatives::Linearization<Real, { super::NX }, { super::NW }>> {
            let mut out = ::skyarm_model::derivatives::Linearization::zeros();
            linearize_into(q, qd, w, &mut out).then_some(out)
        }
    }
}

/// Items formatted for the inside of a macro (prettyplease prints a macro's body as raw
/// tokens: the kernels are formatted as items and their text put in the macro).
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
        let ty = match k.outputs.as_slice() {
            [one] => lanes_type(one),
            _ => quote!(Quantities),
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

fn header(model: &Model) -> String {
    format!(
        "// @generated by skyarm-codegen from {} (spec hash {:016x}). Do not edit: change the\n\
         // spec and rebuild. Coordinates q = [x, y, z, phi, theta, psi, q_1 .. q_n] (docs/spec.md);\n\
         // matrices are arrays of rows.\n",
        std::path::Path::new(&model.source).file_name().map_or(model.source.clone(), |f| f.to_string_lossy().into_owned()),
        model.hash
    )
}

fn module_tokens(model: &Model, derivation: &Derivation, batched: Option<Vec<&Kernel>>) -> TokenStream {
    let name = model.name.as_str();
    let (nq, nu, n_joints) =
        (Literal::usize_unsuffixed(derivation.nq), Literal::usize_unsuffixed(derivation.nu), Literal::usize_unsuffixed(derivation.nq - 6));
    let hash = syn::LitInt::new(&format!("0x{:016x}", model.hash), proc_macro2::Span::call_site());
    let spec_text = model.text.as_str();
    let urdf_text = model.urdf.as_ref().map_or("", |u| u.text.as_str());
    let parameters = parameters_tokens(model);
    let batched = batched.map(|kernels| batched_tokens(&kernels));
    quote! {
        /// The model's name in its spec.
        pub const NAME: &str = #name;
        /// Generalized coordinates: 6 for the base, then the arm joints.
        pub const NQ: usize = #nq;
        /// Arm joints.
        pub const N_JOINTS: usize = #n_joints;
        /// Rotors.
        pub const NU: usize = #nu;
        /// Inputs `w = [u; tau_m]` of the forward dynamics: rotors, then arm joints.
        pub const NW: usize = #nu + #n_joints;
        /// The state `x = [q; qd]` of the linearization.
        pub const NX: usize = 2 * #nq;
        /// FNV-1a 64 of the spec's text (and of its URDF's).
        pub const SPEC_HASH: u64 = #hash;
        /// The spec's text, so that a binary rebuilds the model without the file.
        pub const SPEC: &str = #spec_text;
        /// The URDF the spec refers to (empty when none), for the same reason.
        pub const URDF: &str = #urdf_text;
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

        #batched

        ::skyarm_model::compiled_model!();
    }
}

/// The module `batched`: the batched kernels written once (a macro), instantiated per width
/// and per instruction set.
fn batched_tokens(kernels: &[&Kernel]) -> TokenStream {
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
                    __BATCHED__
                };
            }
            #(#widths)*
        }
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
    let base_com = floats(&model.base_com.0);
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
            base_com: #base_com,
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
    mode: Mode,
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
    fn constant(&self, v: f64) -> TokenStream {
        let lit = literal(v);
        match self.mode {
            Mode::Single => lit,
            Mode::Batched => quote!(Real::splat(#lit)),
        }
    }

    /// The right-hand side of the `let` for an `Add` or `Mul` node.
    fn expression(&self, id: Id, part: usize) -> TokenStream {
        match self.graph.node(id) {
            Node::Add(a, b) => {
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

/// [`return_type`] with `Lanes` (a batched width's inputs and outputs) for `Real`.
fn lanes_type(q: &Quantity) -> TokenStream {
    let text = return_type(q).to_string().replace("Real", "Lanes");
    text.parse().expect("an array type parses")
}

/// Zeros of [`return_type`]'s type (the wrapper's initial value before `_into` fills it).
fn zero_value(q: &Quantity) -> TokenStream {
    let ty = return_type(q);
    // `[Real; r]` -> `[0.0; r]`, `[[Real; c]; r]` -> `[[0.0; c]; r]`.
    let text = ty.to_string().replace("Real", "0.0");
    text.parse().expect("a zero array parses")
}

fn emit_kernel(graph: &Graph, kernel: &Kernel, options: EmitOptions, mode: Mode) -> TokenStream {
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
    let renderer = Renderer { graph, inputs: kernel.inputs, slot, part_of: part_of.clone(), mode };

    let params = kernel.inputs.params();
    let qd_unused =
        kernel.inputs == Inputs::State && !reachable(graph, &roots).iter().any(|&id| matches!(graph.node(id), Node::Velocity(_)));
    let params = if qd_unused { quote!(q: &[Real; NQ], _qd: &[Real; NQ]) } else { params };
    let name = format_ident!("{}", kernel.name);
    let doc = format!(" {}", kernel.doc);
    let ret_ty = match (kernel.outputs.as_slice(), &kernel.aggregate) {
        (_, Some(ty)) => quote!(#ty<Real, NQ>),
        ([one], None) => return_type(one),
        ([position, rotation], None) => {
            let (p, r) = (return_type(position), return_type(rotation));
            quote!((#p, #r))
        }
        _ => quote!(Quantities),
    };
    let zeros = match (kernel.outputs.as_slice(), &kernel.aggregate) {
        (_, Some(ty)) => quote!(#ty::zeros()),
        ([one], None) => zero_value(one),
        ([position, rotation], None) => {
            let (p, r) = (zero_value(position), zero_value(rotation));
            quote!((#p, #r))
        }
        _ => quote!(Quantities::zeros()),
    };
    let into_name = format_ident!("{}_into", kernel.name);
    let into_doc = match mode {
        Mode::Single => {
            format!(" [`{}`] written into `out` (no copy through the stack: what the slice and C interfaces call).", kernel.name)
        }
        Mode::Batched => format!(" `{}` on every lane, written into `out`.", kernel.name),
    };
    let call_args = if qd_unused { quote!(q, _qd) } else { kernel.inputs.args() };
    let wrapper = quote! {
        #[doc = #doc]
        #[inline]
        pub fn #name(#params) -> #ret_ty {
            let mut out = #zeros;
            #into_name(#call_args, &mut out);
            out
        }
    };
    let last = parts.len() - 1;
    let result = |part: usize| -> TokenStream {
        let values: Vec<TokenStream> = kernel.outputs.iter().map(|q| output_value(q, &renderer, part)).collect();
        if let Some(ty) = &kernel.aggregate {
            let fields = kernel.outputs.iter().map(|q| format_ident!("{}", q.name));
            quote!(#ty { #(#fields: #values),* })
        } else if kernel.outputs.len() == 1 {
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
    if mode == Mode::Batched {
        return batched_kernel(kernel, &parts, &into_doc, &body_of, slots, result);
    }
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
    let args = kernel.inputs.args();
    let part_params = kernel.inputs.params();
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

/// A batched kernel: the inputs (arrays of `Lanes`) loaded into registers (`Real`, the
/// instruction set's `simd::Wide`), the same lines as the single-state kernel's, the result
/// stored; every function carries the instruction set's attributes (`#[__isa]`, replaced by
/// the macro's `$isa`). The body is one `unsafe` block: `Wide`'s constructors are unsafe
/// (they need the instruction set, which the attributes and the caller's `Simd` give).
fn batched_kernel(
    kernel: &Kernel,
    parts: &[&[Id]],
    doc: &str,
    body_of: &dyn Fn(usize, &[Id]) -> Vec<TokenStream>,
    slots: usize,
    result: impl Fn(usize) -> TokenStream,
) -> TokenStream {
    let into_name = format_ident!("{}_into", kernel.name);
    let (params, loads, args, part_params) = match kernel.inputs {
        Inputs::Position => {
            (quote!(q: &[Lanes; NQ]), quote!(let q: [Real; NQ] = ::skyarm_model::simd::load(q);), quote!(&q), quote!(q: &[Real; NQ]))
        }
        _ => (
            quote!(q: &[Lanes; NQ], qd: &[Lanes; NQ]),
            quote!(let q: [Real; NQ] = ::skyarm_model::simd::load(q); let qd: [Real; NQ] = ::skyarm_model::simd::load(qd);),
            quote!(&q, &qd),
            quote!(q: &[Real; NQ], qd: &[Real; NQ]),
        ),
    };
    let out_ty = match kernel.outputs.as_slice() {
        [one] => lanes_type(one),
        _ => quote!(super::Quantities),
    };
    let store = |value: TokenStream| quote!(::skyarm_model::simd::store(out, #value););
    if parts.len() == 1 {
        let lines = body_of(0, parts[0]);
        let store = store(result(0));
        return quote! {
            #[doc = #doc]
            #[allow(clippy::all, unused_variables, unused_unsafe)]
            #[__isa]
            pub fn #into_name(#params, out: &mut #out_ty) {
                unsafe {
                    #loads
                    #(#lines)*
                    #store
                }
            }
        };
    }
    let slots_lit = Literal::usize_unsuffixed(slots);
    let mut part_fns = Vec::new();
    let mut calls = Vec::new();
    for (p, ids) in parts.iter().enumerate() {
        let part_name = format_ident!("{}_part{}", kernel.name, p);
        let lines = body_of(p, ids);
        let doc = format!(" Part {} of {} of `{}`.", p + 1, parts.len(), kernel.name);
        part_fns.push(quote! {
            #[doc = #doc]
            #[allow(clippy::all, unused_variables, unused_unsafe)]
            #[inline(never)]
            #[__isa]
            fn #part_name(#part_params, scratch: &mut [Real; #slots_lit]) {
                unsafe {
                    #(#lines)*
                }
            }
        });
        calls.push(quote!(#part_name(#args, &mut scratch);));
    }
    let store = store(result(parts.len()));
    quote! {
        #(#part_fns)*
        #[doc = #doc]
        #[allow(clippy::all, unused_variables, unused_unsafe)]
        #[__isa]
        pub fn #into_name(#params, out: &mut #out_ty) {
            unsafe {
                #loads
                let mut scratch = [Real::splat(0.0); #slots_lit];
                #(#calls)*
                #store
            }
        }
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
