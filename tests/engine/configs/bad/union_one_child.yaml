# expect: bodies[0].shape.of | at least 2
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape:
      type: union
      of:
        - {type: sphere, centre: [0, 0, 0], radius: 1}
