# expect: bodies[0].shape.centre | missing required key 'centre'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: sphere, radius: 1}
