//! The one list of a compiled model's kernels. Every place that names the kernels expands
//! from [`for_each_kernel!`]: the generator's emitter (through [`KERNELS`]), the
//! [`Kernels`](crate::Kernels) trait, the `compiled_model!` macro that implements it, the
//! nalgebra entry points, the registry's slice adapters, the C exports and the C header.
//! Adding a kernel is a row here and its derivation in `skyarm-codegen` (README, "Adding a
//! kernel").
//!
//! A row:
//! - `name`, `into`, `nalgebra`: the function by value, the one that writes into the
//!   caller's memory, and the nalgebra entry point (`macro_rules!` cannot join identifiers);
//! - `inputs`: each argument and its length (`q`, `qd`: `NQ`; `eta = [phi, theta, psi]`: 3);
//! - `output`: `matrix ROWS COLS` (an array of rows), `vector N`, `pose` (`p_e`, `R_e`) or
//!   `quantities` (every quantity of `evaluate`, the flat layout of `registry::Layout`);
//! - `quantities`: what the derivation emits for it, of [`Quantity`](crate::Quantity), whose
//!   shapes multiply out to the output's (a test checks);
//! - `batched`: whether it also has a batched version (README, "Batched kernels");
//! - `doc`: the generated function's documentation; `c_doc`: the C header's comment.

/// Calls `$callback! { (ARGS) ROW ROW ... }` with every row of the kernel table (the module
/// doc), each row as `[name into nalgebra (inputs) (output) [quantities] batched "doc"
/// "c_doc"]`, which a callback matches with
/// `$([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*`: `for_each_kernel!(callback)` or `for_each_kernel!(callback(ARGS))`, ARGS passed
/// through (the model and precision, say). `@crate NAME(ARGS)` calls this crate's exported
/// `NAME` (for the expansions of `compiled_model!` in a generated module).
#[macro_export]
macro_rules! for_each_kernel {
    (@crate $callback:ident $(($($args:tt)*))?) => {
        $crate::for_each_kernel! { @rows [$crate::$callback] ($($($args)*)?) }
    };
    ($callback:ident $(($($args:tt)*))?) => {
        $crate::for_each_kernel! { @rows [$callback] ($($($args)*)?) }
    };
    // `@batched CALLBACK(ARGS)`: the rows with a batched version only.
    (@batched $callback:ident $(($($args:tt)*))?) => {
        $crate::for_each_kernel! { @rows [$crate::for_each_kernel] (@keep [$callback] ($($($args)*)?) []) }
    };
    ((@keep [$($callback:tt)*] ($($args:tt)*) [$($kept:tt)*])) => {
        $($callback)*! { ($($args)*) $($kept)* }
    };
    ((@keep $callback:tt $args:tt [$($kept:tt)*])
        [$name:ident $into:ident $of:ident $inputs:tt $output:tt $quantities:tt yes $doc:literal $c_doc:literal]
        $($rest:tt)*) => {
        $crate::for_each_kernel! {
            (@keep $callback $args [$($kept)* [$name $into $of $inputs $output $quantities yes $doc $c_doc]]) $($rest)*
        }
    };
    ((@keep $callback:tt $args:tt $kept:tt) [$($row:tt)*] $($rest:tt)*) => {
        $crate::for_each_kernel! { (@keep $callback $args $kept) $($rest)* }
    };
    // The rows as a callback reads them: `[name into nalgebra (inputs) (output) [quantities]
    // batched doc c_doc]`, so that a callback's pattern is one line.
    ((@compact [$($callback:tt)*] ($($args:tt)*)) $({
        name: $name:ident, into: $into:ident, nalgebra: $of:ident,
        inputs: $inputs:tt,
        output: $output:tt,
        quantities: $quantities:tt,
        batched: $batched:ident,
        doc: $doc:literal,
        c_doc: $c_doc:literal,
    })*) => {
        $($callback)*! { ($($args)*) $([$name $into $of $inputs $output $quantities $batched $doc $c_doc])* }
    };
    (@rows [$($callback:tt)*] ($($args:tt)*)) => {
        $crate::for_each_kernel! {
            (@compact [$($callback)*] ($($args)*))
            {
                name: mass_matrix, into: mass_matrix_into, nalgebra: mass_matrix_of,
                inputs: (q: NQ),
                output: (matrix NQ NQ),
                quantities: [MassMatrix],
                batched: yes,
                doc: "The inertia matrix `M(q)` (eq. 1), `nq x nq`, symmetric positive definite.",
                c_doc: "M(q), the inertia matrix",
            }
            {
                name: coriolis, into: coriolis_into, nalgebra: coriolis_of,
                inputs: (q: NQ, qd: NQ),
                output: (vector NQ),
                quantities: [Coriolis],
                batched: no,
                doc: "Coriolis and centrifugal forces `c(q, qd) = C(q, qd) qd` (eq. 1).",
                c_doc: "c(q, qd) = C(q, qd) qd, Coriolis and centrifugal generalized forces",
            }
            {
                name: gravity, into: gravity_into, nalgebra: gravity_of,
                inputs: (q: NQ),
                output: (vector NQ),
                quantities: [Gravity],
                batched: no,
                doc: "Gravity `g(q) = dV/dq` (eq. 1): at rest with no input, `qdd = -M^-1 g`.",
                c_doc: "g(q), gravity's generalized forces",
            }
            {
                name: nonlinear_effects, into: nonlinear_effects_into, nalgebra: nonlinear_effects_of,
                inputs: (q: NQ, qd: NQ),
                output: (vector NQ),
                quantities: [NonlinearEffects],
                batched: yes,
                doc: "The bias of eq. (8), `c(q, qd) + g(q)`, in one pass.",
                c_doc: "c(q, qd) + g(q), the bias of the inverse dynamics, in one pass",
            }
            {
                name: jacobian, into: jacobian_into, nalgebra: jacobian_of,
                inputs: (q: NQ),
                output: (matrix 6 NQ),
                quantities: [Jacobian],
                batched: yes,
                doc: "The geometric end-effector Jacobian `J(q)` (eq. 9), `6 x nq`: `[p_e_dot; omega_e] = J qd`, in W.",
                c_doc: "J(q), the end-effector Jacobian in W, [v; omega] = J qd",
            }
            {
                name: jacobian_dot, into: jacobian_dot_into, nalgebra: jacobian_dot_of,
                inputs: (q: NQ, qd: NQ),
                output: (matrix 6 NQ),
                quantities: [JacobianDot],
                batched: no,
                doc: "`Jdot(q, qd)`, the time derivative of `J`, `6 x nq`.",
                c_doc: "dJ/dt(q, qd)",
            }
            {
                name: allocation, into: allocation_into, nalgebra: allocation_of,
                inputs: (eta: 3),
                output: (matrix 6 NU),
                quantities: [Allocation],
                batched: no,
                doc: "The allocation matrix `G_w(eta)` (eq. 6), `6 x nu`: the base's generalized forces are `G_w u`.",
                c_doc: "G_w(eta), eta = [phi, theta, psi]: the base's generalized forces per rotor input (squared speed)",
            }
            {
                name: end_effector, into: end_effector_into, nalgebra: end_effector_of,
                inputs: (q: NQ),
                output: (pose),
                quantities: [Position, Rotation],
                batched: no,
                doc: "The end-effector pose: position `p_e` in W and rotation `R_e` (rows).",
                c_doc: "The end-effector pose: p_e (3, m, in W) then R_e (9, rows)",
            }
            {
                name: evaluate, into: evaluate_into, nalgebra: evaluate_of,
                inputs: (q: NQ, qd: NQ),
                output: (quantities),
                quantities: [MassMatrix, Coriolis, Gravity, Jacobian, JacobianDot, Allocation, Position, Rotation],
                batched: yes,
                doc: "Every quantity at one state, sharing trigonometry and common subexpressions.",
                c_doc: "Every quantity",
            }
        }
    };
}

/// The type of a kernel's output in the table's words, `$t` its scalar (`NQ`, `NU` as in
/// scope where it expands).
#[doc(hidden)]
#[macro_export]
macro_rules! kernel_output {
    ($t:ty; matrix $r:tt $c:tt) => { [[$t; $c]; $r] };
    ($t:ty; vector $n:tt) => { [$t; $n] };
    ($t:ty; pose) => { ([$t; 3], [[$t; 3]; 3]) };
    ($t:ty; quantities) => { $crate::Quantities<$t, NQ, NU> };
}

/// A dimension of a kernel's input or output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// The model's coordinates.
    Nq,
    /// The model's rotors.
    Nu,
    Fixed(usize),
}

impl Dim {
    /// Its value for a model of `nq` coordinates and `nu` rotors.
    pub const fn of(self, nq: usize, nu: usize) -> usize {
        match self {
            Dim::Nq => nq,
            Dim::Nu => nu,
            Dim::Fixed(n) => n,
        }
    }
}

/// What a kernel returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// An array of rows.
    Matrix(Dim, Dim),
    Vector(Dim),
    /// `(p_e, R_e)`: 3 then 3 x 3 (rows).
    Pose,
    /// [`Quantities`](crate::Quantities), the flat layout of `registry::Layout`.
    Quantities,
}

impl Output {
    /// Its entries for a model of `nq` coordinates and `nu` rotors.
    pub const fn entries(self, nq: usize, nu: usize) -> usize {
        match self {
            Output::Matrix(r, c) => r.of(nq, nu) * c.of(nq, nu),
            Output::Vector(n) => n.of(nq, nu),
            Output::Pose => 12,
            Output::Quantities => crate::registry::Layout { nq, nu }.len(),
        }
    }
}

/// One row of the table as data (for the generator and the C header).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kernel {
    pub name: &'static str,
    /// Each argument and its length.
    pub inputs: &'static [(&'static str, Dim)],
    pub output: Output,
    pub quantities: &'static [crate::Quantity],
    pub batched: bool,
    pub doc: &'static str,
    pub c_doc: &'static str,
}

#[doc(hidden)]
#[macro_export]
macro_rules! kernel_dim {
    (NQ) => {
        $crate::kernel_table::Dim::Nq
    };
    (NU) => {
        $crate::kernel_table::Dim::Nu
    };
    ($n:literal) => {
        $crate::kernel_table::Dim::Fixed($n)
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! kernel_output_data {
    (matrix $r:tt $c:tt) => {
        $crate::kernel_table::Output::Matrix($crate::kernel_dim!($r), $crate::kernel_dim!($c))
    };
    (vector $n:tt) => {
        $crate::kernel_table::Output::Vector($crate::kernel_dim!($n))
    };
    (pose) => {
        $crate::kernel_table::Output::Pose
    };
    (quantities) => {
        $crate::kernel_table::Output::Quantities
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! kernel_flag {
    (yes) => {
        true
    };
    (no) => {
        false
    };
}

macro_rules! kernel_data {
    (() $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        /// Every kernel, in the table's order.
        pub const KERNELS: &[Kernel] = &[$(Kernel {
            name: stringify!($name),
            inputs: &[$((stringify!($arg), crate::kernel_dim!($len))),*],
            output: crate::kernel_output_data!($($output)*),
            quantities: &[$(crate::Quantity::$quantity),*],
            batched: crate::kernel_flag!($batched),
            doc: $doc,
            c_doc: $c_doc,
        }),*];
    };
}

for_each_kernel!(kernel_data);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_output_holds_its_quantities_and_names_are_unique() {
        for (nq, nu) in [(7, 6), (13, 8)] {
            for (i, k) in KERNELS.iter().enumerate() {
                let entries: usize = k.quantities.iter().map(|q| q.entries(nq, nu)).sum();
                assert_eq!(entries, k.output.entries(nq, nu), "{}", k.name);
                assert!(KERNELS[..i].iter().all(|o| o.name != k.name), "{} twice", k.name);
            }
        }
        let evaluate = KERNELS.iter().find(|k| k.name == "evaluate").expect("evaluate");
        assert_eq!(evaluate.quantities, &crate::Quantity::ALL[..], "evaluate is the layout");
    }
}
