# expect: bodies[0].shape.type | did you mean 'sphere'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: spere, centre: [0, 0, 0], radius: 1}
