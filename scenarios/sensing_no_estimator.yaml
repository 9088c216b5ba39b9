# scenarios/sensing.yaml flown as the previous default did: the differentiated velocities
# used as measured, no state estimator (docs/simulation.md, "State estimator").
motion_capture_latency: 0.005
velocity_filter_cutoff: 20.0
controller:
  estimator: {enabled: false}
