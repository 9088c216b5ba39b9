//! `skyarm eval`: every model quantity at the given states, as JSON (the cross-checking
//! interface of SPEC.md "Reference values"; keep the keys and layout stable).

use serde::Serialize;
use skyarm_spec::reference::{Reference, allocation};

use super::states::State;

/// One state's quantities; matrices as rows.
#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
pub struct Evaluation {
    pub M: Vec<Vec<f64>>,
    pub c: Vec<f64>,
    pub g: Vec<f64>,
    pub J: Vec<Vec<f64>>,
    pub Jdot: Vec<Vec<f64>>,
    pub Gw: Vec<Vec<f64>>,
    pub pe: Vec<f64>,
    pub Re: Vec<Vec<f64>>,
}

pub fn rows(flat: &[f64], cols: usize) -> Vec<Vec<f64>> {
    flat.chunks(cols).map(<[f64]>::to_vec).collect()
}

/// The numeric reference at each state.
pub fn evaluate_reference(reference: &mut Reference, states: &[State]) -> Vec<Evaluation> {
    let (nq, nu) = (reference.nq(), reference.model().nu());
    states
        .iter()
        .map(|s| {
            let mut gw = vec![0.0; 6 * nu];
            allocation(reference.model(), [s.q[3], s.q[4], s.q[5]], &mut gw);
            let pose = reference.end_effector(&s.q);
            Evaluation {
                M: rows(&reference.mass_matrix(&s.q), nq),
                c: reference.coriolis(&s.q, &s.qd),
                g: reference.gravity(&s.q),
                J: rows(&reference.jacobian(&s.q), nq),
                Jdot: rows(&reference.jacobian_dot(&s.q, &s.qd), nq),
                Gw: rows(&gw, nu),
                pe: pose.pos.0.to_vec(),
                Re: pose.rot.0.iter().map(|r| r.to_vec()).collect(),
            }
        })
        .collect()
}
