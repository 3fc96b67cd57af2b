# expect: bodies[0].shape.type | unknown value 'cube'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: cube, min: [0, 0, 0], max: [1, 1, 1]}
