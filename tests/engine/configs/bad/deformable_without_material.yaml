# expect: bodies[0].material | missing required key 'material'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: deformable
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
