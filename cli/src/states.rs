//! STATES.json: `[{"q": [...], "qd": [...]}, ...]`, checked for shape before any evaluation;
//! with `--derivatives` each state also has `qdd` (nq) and `w` (nu + joints).

use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    #[serde(default)]
    pub qdd: Vec<f64>,
    #[serde(default)]
    pub w: Vec<f64>,
}

/// Reads the states file and checks that every `q` and `qd` has `nq` finite entries.
pub fn read_states(path: &str, nq: usize) -> Result<Vec<State>, String> {
    let text = super::read_text(path)?;
    let states: Vec<State> =
        serde_json::from_str(&text).map_err(|e| format!("{path}: not a list of {{\"q\": [...], \"qd\": [...]}} states: {e}"))?;
    check(path, &states, &[("q", |s| &s.q, nq, "nq"), ("qd", |s| &s.qd, nq, "nq")])?;
    Ok(states)
}

/// The states of `eval --derivatives`: `q`, `qd`, `qdd` (nq) and `w` (`nw` = nu + joints).
pub fn read_derivative_states(path: &str, nq: usize, nw: usize) -> Result<Vec<State>, String> {
    let states = read_states(path, nq)?;
    check(path, &states, &[("qdd", |s| &s.qdd, nq, "nq"), ("w", |s| &s.w, nw, "nu + joints")])?;
    Ok(states)
}

/// A state's field by name, its accessor, the entries it must have and what that size is
/// (for the message).
type Key = (&'static str, fn(&State) -> &Vec<f64>, usize, &'static str);

/// Each state's `key` (read by its accessor) has `n` finite entries.
fn check(path: &str, states: &[State], keys: &[Key]) -> Result<(), String> {
    for (i, s) in states.iter().enumerate() {
        for &(key, field, n, size) in keys {
            let v = field(s);
            if v.len() != n {
                return Err(format!("{path}: state {i}: `{key}` has {} entries, the model has {size} = {n}", v.len()));
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("{path}: state {i}: `{key}[{k}]` is not finite"));
            }
        }
    }
    Ok(())
}
