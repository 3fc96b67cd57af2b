# expect: bodies[1].shape | body 'nothing' holds no particle at particles.spacing = 0.02 m: its shape is empty
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
  - name: nothing
    kind: static
    shape:
      type: intersection
      of:
        - {type: box, min: [0, 0, 0], max: [0.1, 0.1, 0.1]}
        - {type: box, min: [0.5, 0.5, 0.5], max: [0.6, 0.6, 0.6]}
