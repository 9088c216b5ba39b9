# The default scenario with every rotor misplaced on its own, by 2 % of each coordinate
# (times k), on top of the frame-size error: the hover thrust no longer passes through the
# centre of mass, a constant moment the nominal controller starts without knowing.
errors:
  rotor_placement: 0.02
