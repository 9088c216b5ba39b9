//! The one list of the quantities a compiled model computes: the derivations, the emitter,
//! the registry's layout and the tests all take their names and shapes from here, so adding
//! a kernel family touches this list. [`Quantity::ALL`] is `evaluate`'s flat layout, in
//! order; `NonlinearEffects` (`c + g`) has a kernel of its own only (`evaluate` has `c` and
//! `g`, and their sum there cost it 10 % of its time).

/// A quantity of docs/spec.md ("The `eval` interface").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Quantity {
    MassMatrix,
    Coriolis,
    Gravity,
    Jacobian,
    JacobianDot,
    Allocation,
    Position,
    Rotation,
    /// `c(q, qd) + g(q)`, the bias of eq. 8, in one pass (a kernel of its own, not in
    /// `evaluate`).
    NonlinearEffects,
    /// `d tau / d q` of `tau = M qdd + c + g + D qd`, `nq x nq` (`rnea_derivatives`).
    InverseDynamicsPosition,
    /// `d tau / d qd`, `nq x nq` (`rnea_derivatives`).
    InverseDynamicsVelocity,
    /// `dG_w / d eta_j` stacked for `j = phi, theta, psi`, `18 x nu` (inside
    /// `forward_dynamics_derivatives`).
    AllocationDerivative,
}

impl Quantity {
    /// Every quantity of `evaluate`, in layout order.
    pub const ALL: [Quantity; 8] = [
        Quantity::MassMatrix,
        Quantity::Coriolis,
        Quantity::Gravity,
        Quantity::Jacobian,
        Quantity::JacobianDot,
        Quantity::Allocation,
        Quantity::Position,
        Quantity::Rotation,
    ];

    /// The field of `Quantities` and the name in operation counts (`skyarm stats`).
    pub const fn name(self) -> &'static str {
        match self {
            Quantity::MassMatrix => "mass_matrix",
            Quantity::Coriolis => "coriolis",
            Quantity::Gravity => "gravity",
            Quantity::Jacobian => "jacobian",
            Quantity::JacobianDot => "jacobian_dot",
            Quantity::Allocation => "allocation",
            Quantity::Position => "position",
            Quantity::Rotation => "rotation",
            Quantity::NonlinearEffects => "nonlinear_effects",
            Quantity::InverseDynamicsPosition => "dtau_dq",
            Quantity::InverseDynamicsVelocity => "dtau_dqd",
            Quantity::AllocationDerivative => "allocation_derivative",
        }
    }

    /// The key in `skyarm eval`'s JSON.
    pub const fn symbol(self) -> &'static str {
        match self {
            Quantity::MassMatrix => "M",
            Quantity::Coriolis => "c",
            Quantity::Gravity => "g",
            Quantity::Jacobian => "J",
            Quantity::JacobianDot => "Jdot",
            Quantity::Allocation => "Gw",
            Quantity::Position => "pe",
            Quantity::Rotation => "Re",
            Quantity::NonlinearEffects => "nle",
            Quantity::InverseDynamicsPosition => "dtau_dq",
            Quantity::InverseDynamicsVelocity => "dtau_dqd",
            Quantity::AllocationDerivative => "dGw_deta",
        }
    }

    /// `(rows, columns)` for a model with `nq` coordinates and `nu` rotors (a vector is one
    /// column).
    pub const fn shape(self, nq: usize, nu: usize) -> (usize, usize) {
        match self {
            Quantity::MassMatrix | Quantity::InverseDynamicsPosition | Quantity::InverseDynamicsVelocity => (nq, nq),
            Quantity::AllocationDerivative => (18, nu),
            Quantity::Coriolis | Quantity::Gravity | Quantity::NonlinearEffects => (nq, 1),
            Quantity::Jacobian | Quantity::JacobianDot => (6, nq),
            Quantity::Allocation => (6, nu),
            Quantity::Position => (3, 1),
            Quantity::Rotation => (3, 3),
        }
    }

    /// Entries, `rows x columns`.
    pub const fn entries(self, nq: usize, nu: usize) -> usize {
        let (r, c) = self.shape(nq, nu);
        r * c
    }

    /// Whether it depends on the velocities `qd`.
    pub const fn needs_velocity(self) -> bool {
        matches!(
            self,
            Quantity::Coriolis
                | Quantity::JacobianDot
                | Quantity::NonlinearEffects
                | Quantity::InverseDynamicsPosition
                | Quantity::InverseDynamicsVelocity
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_list_is_in_layout_order_and_names_are_unique() {
        for (i, q) in Quantity::ALL.iter().enumerate() {
            assert_eq!(*q as usize, i);
            for other in &Quantity::ALL[..i] {
                assert_ne!(q.name(), other.name());
                assert_ne!(q.symbol(), other.symbol());
            }
        }
    }
}
