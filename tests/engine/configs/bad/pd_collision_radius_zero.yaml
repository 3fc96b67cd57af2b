# expect: pd.collision_radius | must be in (0, 2], got 0
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
pd: {collision_radius: 0}
bodies:
  - name: clot
    kind: deformable
    shape: {type: sphere, centre: [0, 0, 0], radius: 0.003}
    material: {law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000}
