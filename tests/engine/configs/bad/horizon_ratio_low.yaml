# expect: particles.horizon_ratio | [1.5, 6]
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
  horizon_ratio: 1
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
