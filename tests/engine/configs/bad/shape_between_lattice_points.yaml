# expect: bodies[0].shape | holds no particle at particles.spacing = 0.02 m: no lattice point (i + 1/2) d_p
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  - name: speck
    kind: static
    shape: {type: sphere, centre: [0.02, 0.02, 0.02], radius: 0.005}
