# expect: bodies[0].shape.rotate.axis | axis must be nonzero
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/cube_mm.stl, scale: 1.0e-3, rotate: {axis: [0, 0, 0], angle: 30}}
