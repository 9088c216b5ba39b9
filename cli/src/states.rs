//! STATES.json: `[{"q": [...], "qd": [...]}, ...]`, checked for shape before any evaluation.

use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
}

/// Reads the states file and checks that every `q` and `qd` has `nq` finite entries.
pub fn read_states(path: &str, nq: usize) -> Result<Vec<State>, String> {
    let text = super::read_text(path)?;
    let states: Vec<State> =
        serde_json::from_str(&text).map_err(|e| format!("{path}: not a list of {{\"q\": [...], \"qd\": [...]}} states: {e}"))?;
    for (i, s) in states.iter().enumerate() {
        for (key, v) in [("q", &s.q), ("qd", &s.qd)] {
            if v.len() != nq {
                return Err(format!("{path}: state {i}: `{key}` has {} entries, the model has nq = {nq}", v.len()));
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("{path}: state {i}: `{key}[{k}]` is not finite"));
            }
        }
    }
    Ok(states)
}
