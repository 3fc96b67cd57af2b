# expect: run.checkpoint_keep | (allowed: [1, 1e6])
version: 1
run:
  checkpoint_keep: 99999999999
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
