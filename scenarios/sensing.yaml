# The full-uncertainty study's sensing alone (docs/simulation.md): the base reported 5 ms
# late, velocities by filtered differentiation of the sampled positions. The Sec. 4.1
# parameter errors stay as in the default. With no velocity sensor the state estimator is on.
motion_capture_latency: 0.005
velocity_filter_cutoff: 20.0
