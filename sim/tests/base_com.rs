//! `skyarm_controller::base_com` against the numeric reference: a plant whose base mass sits
//! at `c`, written about its centre of mass as the simulator writes it (rotors and the arm's
//! mount moved by `-c`), its inverse dynamics mapped onto the frame's coordinates
//! (`tau_O = J^T tau_c`, `J = d q_c / d q_O`), minus the nominal model's in the same frame
//! state, is the correction's wrench; the arm's torques are unchanged. The test takes
//! `T_dot` by central differences (h = 1e-7: ~1e-14 truncation, ~1e-9 round-off), so the
//! bound is 1e-7 of the largest torque; a wrong term is of the order of the torques.

use skyarm_controller::base_com::base_com_wrench;
use skyarm_spec::linalg::Vec3;
use skyarm_spec::reference::{Reference, base_rotation, euler_rate_matrix};
use skyarm_spec::sample::Rng;

#[test]
fn the_correction_is_the_offset_plant_in_frame_coordinates() {
    let nominal = skyarm_sim::compiled_model(&skyarm_generated::MODELS[0]);
    let n = nominal.nq();
    let mut rng = Rng::new(19);
    for trial in 0..50 {
        let c = Vec3([0, 1, 2].map(|_| 0.08 * rng.gaussian()));
        let mut plant = nominal.clone();
        for r in plant.rotors.iter_mut() {
            r.position = r.position - c;
        }
        plant.mount.pos = plant.mount.pos - c;
        let q: Vec<f64> = (0..n).map(|i| if i < 3 { rng.gaussian() } else { 0.8 * rng.gaussian() }).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.gaussian()).collect();
        let qdd: Vec<f64> = (0..n).map(|_| 3.0 * rng.gaussian()).collect();
        // The centre of mass's state for this frame state.
        let eta = [q[3], q[4], q[5]];
        let t = euler_rate_matrix(eta);
        let rc = base_rotation(eta).mul_vec(c);
        let omega = t.mul_vec(Vec3([qd[3], qd[4], qd[5]]));
        let h = 1e-7;
        let t_dot = {
            let ahead = euler_rate_matrix([0, 1, 2].map(|k| eta[k] + h * qd[3 + k]));
            let behind = euler_rate_matrix([0, 1, 2].map(|k| eta[k] - h * qd[3 + k]));
            ahead.0.iter().zip(behind.0).map(|(a, b)| [0, 1, 2].map(|j| (a[j] - b[j]) / (2.0 * h))).collect::<Vec<_>>()
        };
        let alpha =
            t.mul_vec(Vec3([qdd[3], qdd[4], qdd[5]])) + Vec3([0, 1, 2].map(|i| (0..3).map(|j| t_dot[i][j] * qd[3 + j]).sum::<f64>()));
        let (mut qc, mut qdc, mut qddc) = (q.clone(), qd.clone(), qdd.clone());
        let (v, a) = (omega.cross(rc), alpha.cross(rc) + omega.cross(omega.cross(rc)));
        for k in 0..3 {
            qc[k] += rc.0[k];
            qdc[k] += v.0[k];
            qddc[k] += a.0[k];
        }
        let tau_c = Reference::new(&plant).inverse_dynamics(&qc, &qdc, &qddc);
        let force = Vec3([tau_c[0], tau_c[1], tau_c[2]]);
        let turn = t.tr_mul_vec(rc.cross(force));
        let mut tau_o = tau_c.clone();
        for k in 0..3 {
            tau_o[3 + k] += turn.0[k];
        }
        let tau_nominal = Reference::new(&nominal).inverse_dynamics(&q, &qd, &qdd);
        let correction = base_com_wrench(nominal.base_mass, c.0, nominal.gravity.0, &q, &qd, &qdd);
        let scale = tau_o.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
        for i in 0..n {
            let expected = tau_o[i] - tau_nominal[i];
            let got = if i < 6 { correction[i] } else { 0.0 };
            assert!((expected - got).abs() < 1e-7 * scale, "trial {trial}, row {i}: {expected} vs {got}");
        }
    }
}
