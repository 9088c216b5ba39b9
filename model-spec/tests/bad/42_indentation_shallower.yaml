# expect-field: inertia
# expect-message: indentation: this line is indented 1 space, which matches no block above it
name: bad_model
gravity: [0.0, 0.0, -9.81]
base:
  mass: 2.3
 inertia: [0.0115, 0.0114, 0.0194, 0.0, 0.0, 0.0]  # <-- here
rotors:
  k_f: 3.29e-5
  k_d: 5.06e-7
  u_min: 1.0e4
  u_max: 4.77e5
  star: {count: 6, radius: 0.39, tilt: 0.349, height: 0.0, phase: 0.0}
arm:
  mount: {xyz: [0.0, 0.0, -0.08], rpy: [-1.57, 0.0, 0.0]}
  tool: {xyz: [0.0, 0.0, 0.0], rpy: [1.57, 0.0, 0.0]}
  joints:
    - name: shoulder
      type: revolute
      dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 1.57}
      limits: [-2.5, 2.5]
      damping: 0.0
      mass: 0.15
      com: [-0.1, 0.0, 0.0]
      inertia: [1.0e-5, 5.0e-4, 5.0e-4, 0.0, 0.0, 0.0]
    - name: elbow
      type: revolute
      dh: {a: 0.15, alpha: 0.0, d: 0.0, theta: 0.0}
      mass: 0.1
      com: [-0.075, 0.0, 0.0]
      inertia: [5.0e-6, 1.9e-4, 1.9e-4, 0.0, 0.0, 0.0]
