# Every realistic error at once (docs/simulation.md gives each one's reason), sensed as a
# flight computer senses: an IMU and motion capture through the navigation filter. Besides the
# paper's Sec. 4.1 errors (masses, lengths, inertias, the frame's size; delay, quantisation,
# actuation and sensor noise, rotor lag), scaled by k like them and truncated at 2 sigma:
errors:
  rotor_placement: 0.02      # each rotor coordinate on its own, relative (a length)
  rotor_time_constant: 0.05  # each rotor's lag, relative; the controller keeps 25 ms
  thrust_coefficient: 0.02   # each rotor's k_f, relative
  drag_coefficient: 0.02     # each rotor's k_d, relative
  rotor_axis: 0.005          # each thrust axis tilted, rad, about two axes
  center_of_mass: 0.02       # the base's centre of mass off its frame, per axis, x arm length
  joint_offset: 0.002        # each encoder's zero, rad
# Sensing, not scaled by k:
motion_capture_latency: 0.005  # s
motion_capture_rate: 100.0     # Hz
velocity_filter_cutoff: 20.0   # Hz: joint velocities by filtered differentiation of the encoders
imu:                           # the ICM-42688-P class defaults (docs/simulation.md), and
  rotor_telemetry: {}          # the ESCs' speed reports (2 rad/s, 4 ms late): each rotor's lag identified
rotor_noise_on_reached_speed: true
