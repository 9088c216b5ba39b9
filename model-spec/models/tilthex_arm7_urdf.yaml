# A 7-DoF arm under the Tilt-Hex, from a URDF (tilthex_arm7_urdf.urdf, next to this file): the
# base is the URDF's base_link with every link fixed to it (battery, mount, propellers held
# at zero), the arm the chain from base_link to tool0. The URDF does not describe the rotors'
# thrust, so the spec adds them; positions are from base_link's origin, which is also what
# q[0..3] places (the base's centre of mass is off it, as the URDF says).
name: tilthex_arm7_urdf
urdf:
  file: tilthex_arm7_urdf.urdf
  base_link: base_link
  tip_link: tool0
rotors:
  k_f: 3.29e-5
  k_d: 5.06e-7
  u_min: 1.0e4        # 100 rad/s
  u_max: 4.77e5       # 691 rad/s
  star: {count: 6, radius: 0.39, tilt: 0.349, height: 0.03, phase: 0.0}
