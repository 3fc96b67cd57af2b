# expect: bodies[0].shape | the body holds no particle: no lattice point of spacing 0.001 m lies inside its shape (extent 1e-05 x 1e-05 x 1e-05 m
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/cube_mm.stl, scale: 1.0e-6}
