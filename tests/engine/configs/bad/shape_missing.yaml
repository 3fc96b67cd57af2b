# expect: bodies[0].shape | missing required key 'shape'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
