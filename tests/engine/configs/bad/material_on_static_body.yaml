# expect: bodies[0].material | only allowed when kind is deformable
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.02}
bodies:
  - name: b
    kind: static
    material: {mu: 360, kappa: 1.0e4, rho: 1000}
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
