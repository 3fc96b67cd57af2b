# expect: forcing.sharpening.exponent | [1, 10]
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
forcing:
  sharpening: {type: power, exponent: 12}
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
