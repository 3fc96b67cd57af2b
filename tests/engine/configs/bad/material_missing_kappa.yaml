# expect: bodies[0].material.kappa | missing required key 'kappa'
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.02}
bodies:
  - name: b
    kind: deformable
    material: {mu: 360, rho: 1000}
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
