# expect: particles.spacing | expected a number
version: 1
fluid:
  rho: 1000
particles:
  spacing: small
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
