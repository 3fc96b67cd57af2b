# expect: bodies[0].regions[0].material.mu | missing required key 'mu'
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: deformable
    shape: {type: sphere, centre: [0, 0, 0], radius: 0.003}
    material: {law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000}
    regions:
      - name: soft
        shape: {type: box, min: [0, -1, -1], max: [1, 1, 1]}
        material: {law: ogden, beta: 2, kappa: 2.0e3, rho: 1000}
