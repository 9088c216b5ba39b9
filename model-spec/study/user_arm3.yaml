# Copied unchanged (but for this comment) from the spec a new user wrote for the project's
# robustness study (#19): nobody tuned the controller on it.
# A spec written as a new user would: the Tilt-Hex with a heavier 3-DoF arm (yaw, shoulder, elbow) hanging below.
name: user_arm3
base:
  mass: 2.6
  inertia: [0.014, 0.014, 0.024, 0.0, 0.0, 0.0]
rotors:
  k_f: 3.29e-5
  k_d: 5.06e-7
  u_min: 1.0e4
  u_max: 4.77e5
  star: {count: 6, radius: 0.39, tilt: 0.349, height: 0.0, phase: 0.0}
arm:
  mount: {xyz: [0.0, 0.0, -0.06], rpy: [3.141592653589793, 0.0, 0.0]}
  tool: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  joints:
    - {name: yaw, type: revolute, dh: {a: 0.0, alpha: 1.5707963267948966, d: 0.05, theta: 0.0}, limits: [-3.0, 3.0],
       mass: 0.2, com: [0.0, -0.02, 0.0], inertia: [1.0e-4, 1.0e-4, 1.0e-4, 0.0, 0.0, 0.0]}
    - {name: shoulder, type: revolute, dh: {a: 0.25, alpha: 0.0, d: 0.0, theta: 0.0}, limits: [-2.0, 2.0],
       mass: 0.25, com: [-0.125, 0.0, 0.0], inertia: [2.0e-5, 1.3e-3, 1.3e-3, 0.0, 0.0, 0.0]}
    - {name: elbow, type: revolute, dh: {a: 0.2, alpha: 0.0, d: 0.0, theta: 0.0}, limits: [-2.5, 2.5],
       mass: 0.15, com: [-0.1, 0.0, 0.0], inertia: [1.0e-5, 5.0e-4, 5.0e-4, 0.0, 0.0, 0.0]}
