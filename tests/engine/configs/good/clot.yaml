# A heterogeneous clot on the wall of a tube (the config keys of walls, regions, clamp and adhesion).
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
pd: {collision_radius: 0.6, stability: 1.0}
walls:
  - name: tube
    fluid_region: {type: cylinder, base: [-0.0127, 0, 0], axis: [0.0508, 0, 0], radius: 0.00635}
    region: {type: box, min: [-0.002, -0.007, -0.007], max: [0.016, 0.007, 0]}
bodies:
  - name: clot
    kind: deformable
    shape: {type: box, min: [0, -0.003, -0.00635], max: [0.0142, 0.003, -0.004]}
    material: {law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000, adhesion: 2.0e5}
    clamp: {type: box, min: [0, -1, -1], max: [0.001, 1, 1]}
    regions:
      - name: soft
        shape: {type: box, min: [0.0071, -1, -1], max: [1, 1, 1]}
        material: {law: ogden, mu: 250, beta: 2, kappa: 2.0e3, rho: 1000, adhesion: 0, collision_stiffness: 5.0e5}
