# The paper's configuration (2), Fig. 2b and Table 1: the arm of configuration (1) extended
# by a third elbow (alpha = pi/2, theta offset pi/2) and a wrist whose frame lies
# d = a3 + a4 along the third joint's z axis.
name: tilthex_arm4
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
  mount: {xyz: [0.0, 0.0, -0.08], rpy: [-1.5707963267948966, 0.0, 0.0]}
  tool: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  joints:
    - name: shoulder       # a_1 = 0.18
      type: revolute
      dh: {a: 0.18, alpha: 0.0, d: 0.0, theta: 1.5707963267948966}
      limits: [-2.5, 2.5]
      mass: 0.15
      com: [-0.09, 0.0, 0.0]
      inertia: [1.0e-5, 4.1e-4, 4.1e-4, 0.0, 0.0, 0.0]
    - name: elbow          # a_2 = 0.15
      type: revolute
      dh: {a: 0.15, alpha: 0.0, d: 0.0, theta: 0.0}
      limits: [-2.5, 2.5]
      mass: 0.12
      com: [-0.075, 0.0, 0.0]
      inertia: [6.0e-6, 2.3e-4, 2.3e-4, 0.0, 0.0, 0.0]
    - name: elbow3         # Table 1: a = 0, alpha = pi/2, theta = pi/2 + q_3
      type: revolute
      dh: {a: 0.0, alpha: 1.5707963267948966, d: 0.0, theta: 1.5707963267948966}
      limits: [-2.5, 2.5]
      # link 3 is the first a_3 = 0.1 m of the segment along z_3
      mass: 0.1
      com: [0.0, 0.0, 0.05]
      inertia: [8.5e-5, 8.5e-5, 4.0e-6, 0.0, 0.0, 0.0]
    - name: wrist          # Table 1: d = a_3 + a_4 = 0.1 + 0.08
      type: revolute
      dh: {a: 0.0, alpha: 0.0, d: 0.18, theta: 0.0}
      mass: 0.1
      com: [0.0, 0.0, -0.04]
      inertia: [5.5e-5, 5.5e-5, 3.0e-6, 0.0, 0.0, 0.0]
# The derivative kernels (rnea_derivatives, forward_dynamics_derivatives, linearize) for MPC
# and the LQR example (README, "Linearization for MPC").
kernels:
  derivatives: true
