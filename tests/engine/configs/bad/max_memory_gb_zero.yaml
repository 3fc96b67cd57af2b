# expect: run.max_memory_gb | must be in (0, 1e6]
version: 1
run:
  max_memory_gb: 0
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
