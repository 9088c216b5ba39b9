//! The study's failures set beside the margins: for each error kind with a margin, how many
//! trials drew that error beyond it, and how many of those and of all trials failed. A margin
//! is one error alone at hover; a trial draws all of them at once and flies a figure eight,
//! so a failed trial with no error beyond any margin is one the margins do not explain (the
//! errors' sum, the manoeuvre, saturation, noise).

use super::report::Report;
use crate::experiments::montecarlo::Trial;

/// Each trial's magnitude of the error kind `kind` (as `Margin::kind` names it), in the
/// margin's units: the largest over the rotors where the margin is rotor 1's (the shipped
/// platforms are symmetric), `None` for a kind the study does not draw.
fn drawn(kind: &str, t: &Trial, rotor_time_constant: f64) -> Option<f64> {
    let factor = |name: &str| t.factors.iter().find(|(n, _)| n == name).map(|(_, f)| *f);
    let offset = |name: &str| t.offsets.iter().find(|(n, _)| n == name).map(|(_, x)| *x);
    let rotors =
        |prefix: &str| -> Vec<f64> { t.factors.iter().filter(|(n, _)| n.starts_with(prefix)).map(|(_, f)| *f).collect::<Vec<_>>() };
    if let Some(rest) = kind.strip_prefix("center_of_mass_") {
        let (sign, axis) = rest.split_at(1);
        let c = offset(&format!("com.{}", ["x", "y", "z"].iter().position(|a| *a == axis)?))?;
        let c = if sign == "+" { c } else { -c };
        return Some(c.max(0.0));
    }
    match kind {
        "rotor1_thrust_coefficient_loss" => rotors("k_f.rotor").iter().map(|f| 1.0 - f).reduce(f64::max),
        "rotor1_time_constant" => rotors("rotor_lag.rotor").iter().map(|f| f * rotor_time_constant).reduce(f64::max),
        "rotor_time_constant" => rotors("rotor_lag.rotor").iter().map(|f| f * rotor_time_constant).reduce(f64::min),
        "rotor1_axis_tilt" => {
            let tilts = t.offsets.iter().filter(|(n, _)| n.starts_with("axis.rotor") && n.ends_with(".a"));
            tilts.filter_map(|(n, a)| offset(&n.replace(".a", ".b")).map(|b| a.hypot(b))).reduce(f64::max)
        }
        "base_inertia_scale" => factor("inertia.base").map(|f| f - 1.0),
        "base_inertia_loss" => factor("inertia.base").map(|f| 1.0 - f),
        _ => kind.strip_prefix("link").and_then(|rest| {
            let link = rest.strip_suffix("_inertia_scale")?;
            factor(&format!("inertia.link{link}")).map(|f| f - 1.0)
        }),
    }
}

/// The markdown table for the trials at `k`.
pub fn table(report: &Report, trials: &[Trial], k: f64, rotor_time_constant: f64) -> String {
    let of_k: Vec<&Trial> = trials.iter().filter(|t| t.k == k).collect();
    let failed = of_k.iter().filter(|t| !t.stable).count();
    let mut out = format!(
        "At k = {k}: {failed} of {} trials failed.\n\n| error | margin | trials beyond it | failed of those | failed trials beyond it |\n|---|---|---|---|---|\n",
        of_k.len()
    );
    let mut explained = vec![false; of_k.len()];
    for m in &report.margins {
        let Some(value) = m.value else { continue };
        let beyond: Vec<usize> =
            (0..of_k.len()).filter(|&i| drawn(&m.kind, of_k[i], rotor_time_constant).is_some_and(|x| x > value)).collect();
        if !of_k.iter().any(|t| drawn(&m.kind, t, rotor_time_constant).is_some()) {
            continue;
        }
        let failed_beyond = beyond.iter().filter(|&&i| !of_k[i].stable).count();
        beyond.iter().for_each(|&i| explained[i] = true);
        out += &format!("| {} | {value:.4} {} | {} | {failed_beyond} | {failed_beyond} of {failed} |\n", m.kind, m.unit, beyond.len());
    }
    let unexplained = (0..of_k.len()).filter(|&i| !of_k[i].stable && !explained[i]).count();
    let lucky = (0..of_k.len()).filter(|&i| of_k[i].stable && explained[i]).count();
    out +=
        &format!("\n{unexplained} failed trials had no error beyond its margin; {lucky} trials with one beyond flew the figure eight.\n");
    out
}
