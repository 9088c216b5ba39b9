# The default scenario with the rotor positions known exactly (a CAD-machined frame):
# only the arm, masses and inertias carry the errors of Sec. 4.1.
errors:
  rotor_position: 0.0
