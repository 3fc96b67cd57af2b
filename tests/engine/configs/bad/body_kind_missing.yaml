# expect: bodies[0].kind | missing required key 'kind'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
