"""Plain-number physics kernels (numba-compiled functions of floats): each rule has its home here, and
the 3-DoF right-hand side, the 6-DoF MuJoCo callback and the object layer call it."""
