# expect: bodies[0].shape.axis | nonzero
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: cylinder, base: [0, 0, 0], axis: [0, 0, 0], radius: 1}
