# scenarios/sensing.yaml flown with the state estimator on the measured positions, told the
# motion capture's latency (docs/simulation.md, "State estimator").
motion_capture_latency: 0.005
velocity_filter_cutoff: 20.0
controller:
  estimator: {enabled: true, base_latency: 0.005}
