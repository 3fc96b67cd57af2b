# expect: particles.spacing | missing required key
version: 1
fluid:
  rho: 1000
particles:
  horizon_ratio: 3
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
