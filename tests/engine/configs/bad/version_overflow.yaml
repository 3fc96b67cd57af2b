# expect: version | must be 1, got 4294967297
version: 4294967297
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
