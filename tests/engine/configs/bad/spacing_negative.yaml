# expect: particles.spacing | must be > 0
version: 1
fluid:
  rho: 1000
particles:
  spacing: -0.01
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
