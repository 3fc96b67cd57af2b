# expect: bodies[0].kind | unknown value 'rigid'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: rigid
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
