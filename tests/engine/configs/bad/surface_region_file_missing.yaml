# expect: bodies[0].regions[0].shape.file | surface file not found
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: deformable
    shape: {type: surface, file: surfaces/cube_mm.stl, scale: 1.0e-3}
    material: {mu: 360, kappa: 1.0e4, rho: 1000}
    regions:
      - name: core
        shape: {type: surface, file: surfaces/core.stl, scale: 1.0e-3}
        material: {mu: 250, kappa: 2.0e3, rho: 1000}
