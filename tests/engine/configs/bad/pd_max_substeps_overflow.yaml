# expect: pd.max_substeps | must be in [1, 2147483647], got 4294967297
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
pd:
  max_substeps: 4294967297
bodies:
  - name: b
    kind: deformable
    shape: {type: box, min: [0, 0, 0], max: [0.1, 0.1, 0.1]}
    material: {mu: 360, kappa: 1.0e4, rho: 1000}
