# expect: forcing.sharpening.width | (0, 1]
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
forcing:
  sharpening: {type: tanh, width: 0}
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
