# expect: bodies[0].shape | holds no particle at particles.spacing = 0.001 m: no lattice point (i + 1/2) d_p of its bounding box [0, 9.999999999999999e-6] x [0, 9.999999999999999e-6] x [0, 9.999999999999999e-6] m lies inside it (a surface in mm needs scale: 1e-3)
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/cube_mm.stl, scale: 1.0e-6}
