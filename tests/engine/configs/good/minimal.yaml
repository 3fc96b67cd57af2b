# Only the required keys: everything else takes its default.
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.02}
bodies:
  - name: ball
    kind: prescribed
    shape: {type: sphere, centre: [0, 0, 0], radius: 0.1}
