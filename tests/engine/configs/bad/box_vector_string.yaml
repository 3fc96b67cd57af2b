# expect: bodies[0].shape.min[2] | expected a number
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, z], max: [1, 1, 1]}
