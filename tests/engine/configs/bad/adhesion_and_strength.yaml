# expect: bodies[0].material.adhesion_strength | not both
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: deformable
    shape: {type: sphere, centre: [0, 0, 0], radius: 0.003}
    material: {law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000, adhesion: 6.0e4, adhesion_strength: 650}
