//! Experiment II as the paper's: the obstacle lies in the platform's way (its nominal path,
//! flown without H2 on the ideal plant, passes through the ball and the platform hits it),
//! and with H2 the platform dodges with clearance and at most the paper's 6 deg of pitch, on
//! the report's evaluation seeds.

use skyarm_sim::Scenario;
use skyarm_sim::experiments::paper::{Course2, across_seeds, experiment2_course};
use skyarm_sim::experiments::seeds;

#[test]
fn the_obstacle_is_in_the_way_and_h2_dodges_it() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let Course2 { obstacle, nominal_distance, .. } = experiment2_course("tilthex_arm2", &Scenario::default()).unwrap();
    assert!(nominal_distance < obstacle.radius, "the nominal path passes {nominal_distance} m from a ball of radius {}", obstacle.radius);
    let ideal = across_seeds(&[1], &Scenario::ideal(), "tilthex_arm2").unwrap();
    let contact = ideal[0].two_without.min_clearance_m.unwrap();
    // The cylinder's top is 5 cm above the path and the ball reaches 1 cm below it: ~6 cm deep.
    assert!(contact < -0.04, "without H2 the ideal plant hits the ball: clearance {contact}");
    for s in across_seeds(&seeds::evaluation(5), &Scenario::default(), "tilthex_arm2").unwrap() {
        let (clearance, pitch) = (s.two.min_clearance_m.unwrap(), s.two.max_platform_pitch_rad.to_degrees());
        assert!(s.two.stop.is_none(), "seed {}: stopped {:?}", s.seed, s.two.stop);
        assert!(clearance > 0.0 && pitch <= 6.0, "seed {}: clearance {clearance} m, pitch {pitch} deg", s.seed);
    }
}
