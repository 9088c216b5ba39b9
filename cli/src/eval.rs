//! `skyarm eval`: every model quantity at the given states, as JSON (the cross-checking
//! interface of docs/spec.md, "The `eval` interface"; keep the keys and layout stable).

use serde::Serialize;
use skyarm_model::registry::ModelInfo;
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
    /// `c + g` (one kernel of its own in the generated code).
    pub nle: Vec<f64>,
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
            let (c, g) = (reference.coriolis(&s.q, &s.qd), reference.gravity(&s.q));
            Evaluation {
                M: rows(&reference.mass_matrix(&s.q), nq),
                nle: c.iter().zip(&g).map(|(c, g)| c + g).collect(),
                c,
                g,
                J: rows(&reference.jacobian(&s.q), nq),
                Jdot: rows(&reference.jacobian_dot(&s.q, &s.qd), nq),
                Gw: rows(&gw, nu),
                pe: pose.pos.0.to_vec(),
                Re: pose.rot.0.iter().map(|r| r.to_vec()).collect(),
            }
        })
        .collect()
}

/// One state's derivatives (`eval --derivatives`, docs/spec.md): `dtau_dq`, `dtau_dqd` at
/// `(q, qd, qdd)`, `qdd_fd` and its partials at `(q, qd, w)`; matrices as rows.
#[derive(Debug, Serialize)]
pub struct DerivativeEvaluation {
    #[serde(flatten)]
    pub quantities: Evaluation,
    pub dtau_dq: Vec<Vec<f64>>,
    pub dtau_dqd: Vec<Vec<f64>>,
    pub qdd_fd: Vec<f64>,
    pub dqdd_dq: Vec<Vec<f64>>,
    pub dqdd_dqd: Vec<Vec<f64>>,
    pub dqdd_dw: Vec<Vec<f64>>,
}

/// The reference's quantities and derivatives at each state.
pub fn evaluate_reference_derivatives(reference: &mut Reference, states: &[State]) -> Result<Vec<DerivativeEvaluation>, String> {
    let quantities = evaluate_reference(reference, states);
    let nq = reference.nq();
    states
        .iter()
        .zip(quantities)
        .enumerate()
        .map(|(i, (s, quantities))| {
            let id = reference.inverse_dynamics_derivatives(&s.q, &s.qd, &s.qdd);
            let fd = reference.forward_dynamics_derivatives(&s.q, &s.qd, &s.w).map_err(|e| format!("state {i}: {e}"))?;
            Ok(DerivativeEvaluation {
                quantities,
                dtau_dq: rows(&id.dtau_dq, nq),
                dtau_dqd: rows(&id.dtau_dqd, nq),
                qdd_fd: fd.qdd,
                dqdd_dq: rows(&fd.dqdd_dq, nq),
                dqdd_dqd: rows(&fd.dqdd_dqd, nq),
                dqdd_dw: rows(&fd.dqdd_dw, s.w.len()),
            })
        })
        .collect()
}

/// A compiled model by name, or the list of those that exist.
pub fn compiled_model(name: &str) -> Result<&'static ModelInfo, String> {
    skyarm_sim::registry::find(name).map(|m| m.info())
}

/// The generated kernels at each state (f64, or f32 when `single` is set).
pub fn evaluate_generated(info: &ModelInfo, states: &[State], single: bool) -> Vec<Evaluation> {
    let layout = info.layout();
    let mut out = vec![0.0f64; layout.len()];
    states
        .iter()
        .map(|s| {
            let mut nle = vec![0.0f64; info.nq];
            let ok = if single {
                let narrow = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
                let (q, qd) = (narrow(&s.q), narrow(&s.qd));
                let (mut o32, mut n32) = (vec![0.0f32; layout.len()], vec![0.0f32; info.nq]);
                let r = (info.f32.evaluate)(&q, &qd, &mut o32).and((info.f32.nonlinear_effects)(&q, &qd, &mut n32));
                for (o, x) in out.iter_mut().zip(&o32).chain(nle.iter_mut().zip(&n32)) {
                    *o = *x as f64;
                }
                r
            } else {
                (info.f64.evaluate)(&s.q, &s.qd, &mut out).and((info.f64.nonlinear_effects)(&s.q, &s.qd, &mut nle))
            };
            debug_assert!(ok.is_ok(), "states were checked against nq");
            Evaluation {
                M: rows(&out[layout.mass_matrix()], info.nq),
                c: out[layout.coriolis()].to_vec(),
                g: out[layout.gravity()].to_vec(),
                J: rows(&out[layout.jacobian()], info.nq),
                Jdot: rows(&out[layout.jacobian_dot()], info.nq),
                Gw: rows(&out[layout.allocation()], info.nu),
                pe: out[layout.position()].to_vec(),
                Re: rows(&out[layout.rotation()], 3),
                nle,
            }
        })
        .collect()
}
