# expect: bodies[0].motion.velocity[1] | finite
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: b
    kind: prescribed
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
    motion: {velocity: [1, .nan, 0]}
