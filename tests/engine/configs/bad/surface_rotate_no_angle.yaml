# expect: bodies[0].shape.rotate.angle | missing required key 'angle'
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/cube_mm.stl, scale: 1.0e-3, rotate: {axis: [0, 0, 1]}}
