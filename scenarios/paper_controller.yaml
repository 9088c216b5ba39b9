# The paper's controller as written (Sec. 3), on the default plant: eq. (8) without the
# disturbance observers (momentum or velocity), the state estimator or the centre-of-mass estimation; rotor speeds commanded as allocated (no rotor lead); eq. (11) with
# the plain pseudo-inverse (no damping near singularities); eq. (17) z = -grad H without
# self-motion damping (K_N = 0); H3 as eq. (20) reads (no 1/gamma^2, no bound on its
# stiffness); H2's force inverse to
# the distance all the way to 1 mm and its plain gradient on the attitude; the joint acceleration
# not bounded by the rotors.
# The paper gives no gains: eq. (12)-(13) critically damped at 10 rad/s (position) and
# 15 rad/s (orientation), what this project flew before softening them; H1-H3 gains and the
# maximum tilt are the defaults (docs/simulation.md).
controller:
  observer: {enabled: false}
  momentum_observer: {enabled: false}
  estimator: {enabled: false}
  com_estimation: {enabled: false}
  rotor_lead: {enabled: false}
  inverse: {lambda_max: 0.0}
  bounded_acceleration: {enabled: false}   # the allocation's plain clamp
  null_damping: 0.0
  joint_limits: {normalized: false, bounded: false}
  obstacle_avoidance: {closest_distance: 0.001, attitude_weight: 1.0}
  gains: {position: 100.0, velocity: 20.0, orientation: 225.0, angular_velocity: 30.0}
