//! The states of a closed-loop flight of the nominal model, for timing the control law as a
//! flight computer runs it: each step follows from the last one's command, so the momentum
//! observer sees accelerations the plant really had and the inputs stay within the rotors'
//! reach unless the motion asks for more. The plant is the compiled model itself,
//!
//! `M(q) qdd + c(q, qd) + D qd + g(q) = [G_w(q) omega^2; tau_arm]`,
//!
//! with each rotor's speed `omega` a first-order lag of the commanded one (the rotor lead's
//! assumed time constant) and semi-implicit Euler at a quarter of the control period. The end
//! effector is asked to move from rest along `p_0 + A (1 - cos w t, (1 - cos 2 w t) / 2, 0)`,
//! `A` = 5 cm, one period of `w` over the flight, its orientation held. Simpler than the
//! simulator (no delay, no sensors, no perturbation): its purpose is realistic consecutive
//! states, not a study.

use skyarm_controller::{Controller, Desired, Kernels, Output, Robot, RotorLead};
use skyarm_model::{Quantities, cholesky};

/// A flight's states, the desired motion at each and whether the law bounded the
/// acceleration there.
pub struct FlightStates<const NQ: usize> {
    pub q: Vec<[f64; NQ]>,
    pub qd: Vec<[f64; NQ]>,
    pub desired: Vec<Desired<f64>>,
    pub bounded: usize,
}

/// `steps` control steps of the default controller from rest at `start`, or why the flight
/// could not be flown (a control fault, a singular `M`, a state that is not finite).
pub fn closed_loop<M: Robot<NQ, NU>, const NQ: usize, const NU: usize>(
    start: &[f64; NQ],
    steps: usize,
) -> Result<FlightStates<NQ>, String> {
    let mut law = Controller::<M, f64, NQ, NU>::default();
    let period = law.settings().period;
    let (p0, rotation) = <M as Kernels<f64, NQ, NU>>::end_effector(start);
    let w = 2.0 * core::f64::consts::PI / (steps as f64 * period);
    let desired_at = |t: f64| {
        let (a, (s, c), (s2, c2)) = (0.05, (w * t).sin_cos(), (2.0 * w * t).sin_cos());
        let mut d = Desired::at_rest([p0[0] + a * (1.0 - c), p0[1] + a * (1.0 - c2) / 2.0, p0[2]], rotation);
        d.velocity = [a * w * s, a * w * s2, 0.0];
        d.acceleration = [a * w * w * c, 2.0 * a * w * w * c2, 0.0];
        d
    };
    let (mut q, mut qd) = (*start, [0.0; NQ]);
    let mut speeds: Option<[f64; NU]> = None;
    let mut out = Output::default();
    let mut flight =
        FlightStates { q: Vec::with_capacity(steps), qd: Vec::with_capacity(steps), desired: Vec::with_capacity(steps), bounded: 0 };
    const SUBSTEPS: usize = 4;
    let dt = period / SUBSTEPS as f64;
    let lag = 1.0 - (-dt / RotorLead::default().time_constant).exp();
    let mut k = Quantities::<f64, NQ, NU>::zeros();
    for step in 0..steps {
        let desired = desired_at(step as f64 * period);
        law.step(&q, &qd, &desired, &mut out).map_err(|e| format!("step {step}: {e:?}"))?;
        flight.q.push(q);
        flight.qd.push(qd);
        flight.desired.push(desired);
        flight.bounded += usize::from(out.report.bounded);
        let commanded = out.rotors.map(f64::sqrt);
        let omega = speeds.get_or_insert(commanded);
        for _ in 0..SUBSTEPS {
            for (o, c) in omega.iter_mut().zip(&commanded) {
                *o += lag * (c - *o);
            }
            <M as Kernels<f64, NQ, NU>>::evaluate_into(&q, &qd, &mut k);
            let applied: [f64; NQ] = core::array::from_fn(|r| {
                let force = if r < 6 { (0..NU).map(|i| k.allocation[r][i] * omega[i] * omega[i]).sum() } else { out.tau[r] };
                force - k.coriolis[r] - k.gravity[r] - M::PARAMETERS.damping[r] * qd[r]
            });
            let l = cholesky::factor(&k.mass_matrix).ok_or_else(|| format!("step {step}: M is not positive definite"))?;
            let qdd = cholesky::solve(&l, applied);
            for i in 0..NQ {
                qd[i] += dt * qdd[i];
                q[i] += dt * qd[i];
            }
        }
        if q.iter().chain(&qd).any(|x| !x.is_finite()) {
            return Err(format!("step {step}: the state is not finite"));
        }
    }
    Ok(flight)
}

#[cfg(test)]
mod tests {
    use super::*;
    use skyarm_generated::tilthex_arm4::{Model, NQ, NU};

    /// The flight is a flight: the law holds the nominal plant on the path without bounding
    /// the acceleration. The error is the rotors' lag and the path's start from rest, millimetres
    /// (a plant that drifted or a state sequence that jumped would show centimetres).
    #[test]
    fn the_nominal_model_follows_the_path_within_the_rotor_bounds() {
        let mut start = [0.0; NQ];
        start[2] = 1.0;
        let f = closed_loop::<Model, NQ, NU>(&start, 1000).unwrap();
        let error = |i: usize| {
            let (p, _) = <Model as Kernels<f64, NQ, NU>>::end_effector(&f.q[i]);
            (0..3).map(|k| (p[k] - f.desired[i].position[k]).powi(2)).sum::<f64>().sqrt()
        };
        let worst = (0..1000).map(error).fold(0.0, f64::max);
        assert_eq!(f.bounded, 0);
        assert!(worst < 2e-3, "{worst} m");
    }
}
