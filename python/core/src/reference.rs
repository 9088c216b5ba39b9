//! A spec loaded at run time (`skyarm.load`), evaluated by the numeric reference
//! (`skyarm_spec::reference`: RNEA, CRBA, kinematics by velocity propagation): a kernel's
//! output is its quantities of the kernel table, each computed by the reference, one after
//! the other in the table's flat layout.

use std::sync::Mutex;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use skyarm_model::Quantity;
use skyarm_model::kernel_table::Kernel;
use skyarm_spec::reference::{Reference, allocation};

use crate::states::StateInputs;

/// The reference of one spec (its workspace is reused across calls, hence the lock).
pub struct ReferenceModel {
    pub reference: Mutex<Reference>,
}

impl ReferenceModel {
    pub fn new(model: &skyarm_spec::Model) -> ReferenceModel {
        ReferenceModel { reference: Mutex::new(Reference::new(model)) }
    }

    pub fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Reference>> {
        self.reference.lock().map_err(|_| PyValueError::new_err("the reference model was poisoned by an earlier panic"))
    }

    /// `kernel`'s outputs at every state into `out` (states one after the other).
    pub fn run(&self, kernel: &Kernel, inputs: &StateInputs<'_, f64>, out: &mut [f64]) -> PyResult<()> {
        let mut reference = self.lock()?;
        let (nq, nu) = (reference.nq(), reference.model().nu());
        let entries = kernel.output.entries(nq, nu);
        for s in 0..inputs.states {
            let mut at = s * entries;
            for &quantity in kernel.quantities {
                let n = quantity.entries(nq, nu);
                quantity_into(&mut reference, quantity, inputs.q(s), inputs.qd(s), &mut out[at..at + n]);
                at += n;
            }
        }
        Ok(())
    }
}

/// One quantity of docs/spec.md by the reference, row-major.
pub fn quantity_into(reference: &mut Reference, quantity: Quantity, q: &[f64], qd: &[f64], out: &mut [f64]) {
    match quantity {
        Quantity::MassMatrix => reference.mass_matrix_into(out, q),
        Quantity::Coriolis => reference.coriolis_into(out, q, qd),
        Quantity::Gravity => reference.gravity_into(out, q),
        Quantity::NonlinearEffects => reference.bias_into(out, q, qd),
        Quantity::Jacobian => reference.jacobian_into(out, q),
        Quantity::JacobianDot => reference.jacobian_dot_into(out, q, qd),
        Quantity::Allocation => allocation(reference.model(), [q[3], q[4], q[5]], out),
        Quantity::Position => out.copy_from_slice(&reference.end_effector(q).pos.0),
        Quantity::Rotation => {
            let r = reference.end_effector(q).rot.0;
            for (row, values) in out.chunks_exact_mut(3).zip(r) {
                row.copy_from_slice(&values);
            }
        }
        Quantity::InverseDynamicsPosition | Quantity::InverseDynamicsVelocity | Quantity::AllocationDerivative => {
            unreachable!("{quantity:?} is a derivative kernel's, not a row of the kernel table")
        }
    }
}
