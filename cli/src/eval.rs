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

/// The generated kernels' quantities and derivatives at each state (f64, or f32 when
/// `single` is set); an error for a model compiled without derivative kernels.
pub fn evaluate_generated_derivatives(info: &ModelInfo, states: &[State], single: bool) -> Result<Vec<DerivativeEvaluation>, String> {
    if info.derivatives_f64.is_none() {
        return Err(format!(
            "eval --derivatives: model {} was compiled without derivative kernels; add `kernels: {{derivatives: true}}` to its spec and rebuild (or use --spec for the numeric reference's)",
            info.name
        ));
    }
    let quantities = evaluate_generated(info, states, single);
    let (nq, nw) = (info.nq, info.nu + info.nq - 6);
    let (nn, fd_len) = (nq * nq, nq * (1 + 2 * nq + nw));
    states
        .iter()
        .zip(quantities)
        .enumerate()
        .map(|(i, (s, quantities))| {
            let (mut id, mut fd) = (vec![0.0f64; 2 * nn], vec![0.0f64; fd_len]);
            let result = match (single, &info.derivatives_f64, &info.derivatives_f32) {
                (false, Some(k), _) => {
                    (k.rnea_derivatives)(&s.q, &s.qd, &s.qdd, &mut id).and((k.forward_dynamics_derivatives)(&s.q, &s.qd, &s.w, &mut fd))
                }
                (true, _, Some(k)) => {
                    let narrow = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
                    let (q, qd, qdd, w) = (narrow(&s.q), narrow(&s.qd), narrow(&s.qdd), narrow(&s.w));
                    let (mut id32, mut fd32) = (vec![0.0f32; 2 * nn], vec![0.0f32; fd_len]);
                    let r = (k.rnea_derivatives)(&q, &qd, &qdd, &mut id32).and((k.forward_dynamics_derivatives)(&q, &qd, &w, &mut fd32));
                    for (o, x) in id.iter_mut().zip(&id32).chain(fd.iter_mut().zip(&fd32)) {
                        *o = f64::from(*x);
                    }
                    r
                }
                _ => unreachable!("both precisions have derivative kernels or neither"),
            };
            result.map_err(|e| format!("state {i}: {e}"))?;
            Ok(DerivativeEvaluation {
                quantities,
                dtau_dq: rows(&id[..nn], nq),
                dtau_dqd: rows(&id[nn..], nq),
                qdd_fd: fd[..nq].to_vec(),
                dqdd_dq: rows(&fd[nq..nq + nn], nq),
                dqdd_dqd: rows(&fd[nq + nn..nq + 2 * nn], nq),
                dqdd_dw: rows(&fd[nq + 2 * nn..], nw),
            })
        })
        .collect()
}
