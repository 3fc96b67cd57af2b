# expect: walls[0].patches | give fluid_region or patches, not both
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
walls:
  - name: tube
    fluid_region: {type: cylinder, base: [0, 0, 0], axis: [0.05, 0, 0], radius: 0.006}
    patches: [wall]
bodies:
  - name: clot
    kind: deformable
    shape: {type: box, min: [0, 0, 0], max: [0.004, 0.004, 0.004]}
    material: {law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000}
