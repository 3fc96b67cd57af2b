# expect: bodies[0].shape.of[1].of[0].radius | must be > 0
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
        - type: intersection
          of:
            - {type: sphere, centre: [0, 0, 0], radius: -2}
            - {type: box, min: [0, 0, 0], max: [1, 1, 1]}
