# expect: bodies[0].name | missing required key 'name'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
