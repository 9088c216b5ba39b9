# The paper's configuration (1), Fig. 2a: the LAAS Tilt-Hex (2.3 kg, 0.39 m arms, 20 degree
# alternating tilt) carrying a two-link planar arm whose elbow axes are parallel to y_R,
# hanging below the platform. The tool frame puts y_E along the elbow axes, so that
# experiment I (a full turn of the end-effector about y_E, in place) only needs the
# unlimited second joint.
name: tilthex_arm2
gravity: [0.0, 0.0, -9.81]
base:
  mass: 2.3
  inertia: [0.0115, 0.0114, 0.0194, 0.0, 0.0, 0.0]
rotors:
  k_f: 3.29e-5
  k_d: 5.06e-7
  u_min: 1.0e4        # 100 rad/s
  u_max: 4.77e5       # 691 rad/s
  star: {count: 6, radius: 0.39, tilt: 0.349, height: 0.0, phase: 0.0}
arm:
  # z_0 = y_R (Rx(-pi/2)), x_0 = x_R, y_0 = -z_R: the arm moves in the x-z plane of R.
  mount: {xyz: [0.0, 0.0, -0.08], rpy: [-1.5707963267948966, 0.0, 0.0]}
  # y_E = z_2 (the elbow axis), x_E = x_2 along the last link.
  tool: {xyz: [0.0, 0.0, 0.0], rpy: [1.5707963267948966, 0.0, 0.0]}
  joints:
    - name: shoulder
      type: revolute
      # theta = pi/2 hangs the first link straight down (along y_0 = -z_R).
      dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 1.5707963267948966}
      limits: [-2.5, 2.5]
      damping: 0.0
      mass: 0.15
      com: [-0.1, 0.0, 0.0]
      # a 0.2 m rod of 0.15 kg along x: m L^2 / 12 = 5e-4 about y and z
      inertia: [1.0e-5, 5.0e-4, 5.0e-4, 0.0, 0.0, 0.0]
    - name: elbow
      type: revolute
      dh: {a: 0.15, alpha: 0.0, d: 0.0, theta: 0.0}
      # no limits: the elbow turns freely, as experiment I needs
      damping: 0.0
      mass: 0.1
      com: [-0.075, 0.0, 0.0]
      inertia: [5.0e-6, 1.9e-4, 1.9e-4, 0.0, 0.0, 0.0]
