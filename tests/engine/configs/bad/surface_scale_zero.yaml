# expect: bodies[0].shape.scale | must be > 0, got 0
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/cube_mm.stl, scale: 0}
