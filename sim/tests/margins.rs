//! `skyarm margins` against flights. A margin says that below it every mode of the hover
//! grows by less than `e` within `GROWTH_HORIZON` (10 s) and above it one grows faster; a
//! flight kicked off the fixed point shows which: between its 5th and 10th second a
//! perturbation in the linear regime grows by the dominant mode's `|z|^(5 s / T)`, under
//! `e^(1/2)` below the margin and over it above (or the flight stops). Checked at 0.9 and
//! 1.1 times three kinds' margins on two models; and an error of zero magnitude is the
//! nominal loop to round-off. Not rotor 1's thrust-coefficient loss on tilthex_arm4: with
//! the momentum observer (the default since 2026-12-22) its margin, 0.44, is set by a mode
//! that at 1.1 times it grows by `|z|^2500 = 1.9` in 5 s, which the kicked flight's slower
//! decaying modes hide within 10 s (the flight shrinks by 0.77). The flights have the joint acceleration's bound by the rotors
//! off (`bounded_acceleration.rs`): it acts only where a rotor reaches its bound, which no
//! linearisation sees past, and there it holds flights the linear loop loses.

use skyarm_sim::Scenario;
use skyarm_sim::margins::report::with_hover;
use skyarm_sim::margins::{ErrorKind, GROWTH_HORIZON, Hover, linearize_with, margin};

fn growth(hover: &Hover, kind: ErrorKind, m: f64) -> (f64, Option<String>) {
    let lin = linearize_with(hover, kind, m).expect("a stable loop below its margin linearises; past it too, near it");
    let (d, stop) = kind.apply(hover, m).kicked(&lin, 1e-4, 10.0).expect("the kicked flights start");
    let period = hover.scenario.control_period;
    let window = |from: f64, to: f64| {
        let (a, b) = ((from / period) as usize, ((to / period) as usize).min(d.len()));
        d[a.min(b)..b].iter().fold(0.0f64, |m, v| m.max(*v))
    };
    if stop.is_some() {
        return (f64::INFINITY, stop);
    }
    (window(9.0, 10.0) / window(4.0, 5.0), None)
}

fn check(model: &str, kinds: &[ErrorKind]) {
    check_in(model, Scenario::default(), kinds)
}

fn check_in(model: &str, mut scenario: Scenario, kinds: &[ErrorKind]) {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    // The map spans several control periods with the IMU suite; 5 s of it still grow by
    // `|z|^(5 s / map)`, the critical `|z|` being `exp(map / GROWTH_HORIZON)`.
    let threshold = (5.0 / GROWTH_HORIZON).exp();
    scenario.controller.bounded_acceleration.enabled = Some(false);
    with_hover(model, &scenario, None, |hover| {
        for &kind in kinds {
            let found = margin(hover, kind);
            let value = found.value.unwrap_or_else(|| panic!("{model} {}: a margin in range ({})", found.kind, found.limited_by));
            // The margin as a magnitude of the kind (the time constant and delay are reported
            // as reached).
            let m = match kind {
                ErrorKind::RotorTimeConstant(_) => value - hover.scenario.rotor_time_constant,
                ErrorKind::Delay => value - hover.scenario.delay,
                _ => value,
            };
            let (below, stop) = growth(hover, kind, 0.9 * m);
            assert!(below < threshold && stop.is_none(), "{model} {}: at 0.9 x {value} it grows {below} in 5 s ({stop:?})", found.kind);
            let (above, stop) = growth(hover, kind, 1.1 * m);
            assert!(above > threshold, "{model} {}: at 1.1 x {value} it grows only {above} in 5 s ({stop:?})", found.kind);
        }
        Ok(())
    })
    .unwrap();
}

#[test]
fn margins_hold_in_flight_on_the_paper_platform() {
    check("tilthex_arm2", &[ErrorKind::Delay, ErrorKind::RotorTimeConstant(None), ErrorKind::CenterOfMass(2, 1)]);
}

#[test]
fn margins_hold_in_flight_on_the_four_link_arm() {
    check("tilthex_arm4", &[ErrorKind::Delay, ErrorKind::RotorTimeConstant(Some(0)), ErrorKind::RotorTimeConstant(None)]);
}

/// Every realistic error's sensing (the IMU suite, its ESCs' reports, motion capture at
/// 100 Hz 5 ms late; the errors themselves off, as in every margin). The loop carries the navigation filter's newest states and the
/// frames and reports in flight, and is periodic over one motion-capture interval (5
/// control periods).
#[test]
fn margins_hold_in_flight_with_the_imu_suite() {
    check_in("tilthex_arm4", Scenario::full_uncertainty(), &[ErrorKind::BaseInertiaLoss]);
}

#[test]
fn an_error_of_zero_is_the_nominal_loop() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    with_hover("tilthex_arm2", &Scenario::default(), None, |hover| {
        let nominal = hover.linearize()?;
        assert!(nominal.spectral_radius < 1.0, "the shipped controller hovers: {}", nominal.spectral_radius);
        for kind in ErrorKind::all(hover.nominal.joints.len(), 2) {
            let zero = kind.apply(hover, 0.0).linearize()?;
            // The same loop from the same start: the same numbers, bit for bit.
            assert_eq!(zero.spectral_radius, nominal.spectral_radius, "{}", kind.name());
        }
        Ok(())
    })
    .unwrap();
}
