# expect: walls[0] | a wall needs fluid_region (a shape) or patches (wall patches of the mesh)
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
walls:
  - name: tube
    thickness: 0.003
bodies:
  - name: clot
    kind: deformable
    shape: {type: sphere, centre: [0, 0, 0], radius: 0.003}
    material: {law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000}
