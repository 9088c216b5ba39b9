# expect-field: kernels.derivatives
# expect-message: invalid boolean
name: bad_model
gravity: [0.0, 0.0, -9.81]
base:
  mass: 2.3
  inertia: [0.0115, 0.0114, 0.0194, 0.0, 0.0, 0.0]
rotors:
  k_f: 3.29e-5
  k_d: 5.06e-7
  u_min: 1.0e4
  u_max: 4.77e5
  star: {count: 6, radius: 0.39, tilt: 0.349, height: 0.0, phase: 0.0}
arm:
  mount: {xyz: [0.0, 0.0, -0.08], rpy: [-1.57, 0.0, 0.0]}
  tool: {xyz: [0.0, 0.0, 0.0], rpy: [1.57, 0.0, 0.0]}
  joints: []
kernels:
  derivatives: yes please  # <-- here
