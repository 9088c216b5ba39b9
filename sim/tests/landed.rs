//! The land detector (`Controller::set_landed`): while the vehicle is landed, the law's
//! disturbance estimates and its centre-of-mass estimate hold still, and from the step it is
//! airborne they learn again. The law is fed measurements that disagree with what it asks
//! (the base speeding up along x while it commands a hover), which every estimate would take
//! up at once: landed, each stays exactly as it was (here zero); airborne, each moves.

use skyarm_controller::estimator::Estimator;
use skyarm_controller::observer::Observer;
use skyarm_controller::{ComEstimation, Desired, MomentumObserver};
use skyarm_sim::experiments::setup::{bent_arm, model, start_state};
use skyarm_sim::flight::{Flight, Precision};

/// The disturbance estimate and the centre of mass after `steps` steps of the disagreeing
/// measurements, landed or not.
fn after(flight: &mut dyn Flight, q0: &[f64], desired: &Desired, landed: bool, steps: usize) -> (Vec<f64>, [f64; 3]) {
    flight.set_landed(landed);
    let period = flight.settings().period;
    let mut q = q0.to_vec();
    let mut qd = vec![0.0; q0.len()];
    for _ in 0..steps {
        qd[0] += 0.5 * period;
        qd[4] += 0.3 * period;
        q.iter_mut().zip(&qd).for_each(|(x, v)| *x += period * v);
        flight.step(&q, &qd, desired).expect("the law steps");
    }
    (flight.disturbance(), flight.base_com())
}

fn check(estimator: bool) {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let p = model("tilthex_arm4").unwrap();
    let q0 = start_state(&p.model, 1.5, &bent_arm(&p.model));
    let (position, rotation) = p.end_effector(&q0);
    let desired = Desired::at_rest(position, rotation);
    let mut flight = p.controller(Precision::F64);
    let mut s = *flight.settings();
    s.estimator = estimator.then(Estimator::default);
    s.observer = Some(Observer::default());
    s.momentum_observer = Some(MomentumObserver::default());
    s.com_estimation = Some(ComEstimation::default());
    flight.set_settings(s);
    let (landed, com) = after(flight.as_mut(), &q0, &desired, true, 200);
    assert!(landed.iter().all(|&w| w == 0.0) && com == [0.0; 3], "landed: {landed:?}, {com:?}");
    let (airborne, com) = after(flight.as_mut(), &q0, &desired, false, 200);
    assert!(airborne[0].abs() > 0.1 && com != [0.0; 3], "airborne: {airborne:?}, {com:?}");
}

#[test]
fn landed_the_estimator_and_the_centre_of_mass_hold_still() {
    check(true);
}

#[test]
fn landed_the_velocity_observer_holds_still() {
    check(false);
}
