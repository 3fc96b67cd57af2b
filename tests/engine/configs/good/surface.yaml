# A clot from a surface file (a 10 mm cube in mm, beside this file), with a surface region and clamp, on a wall
# whose fluid side is also a surface (the same cube, grown): every place a shape is accepted.
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
walls:
  - name: box_wall
    fluid_region: {type: surface, file: surfaces/cube_mm.stl, scale: 2.0e-3, translate: [-0.005, -0.005, 0]}
    region: {type: surface, file: surfaces/cube_mm.stl, scale: 3.0e-3, translate: [-0.01, -0.01, -0.01]}
bodies:
  - name: clot
    kind: deformable
    shape: {type: surface, file: surfaces/cube_mm.stl, scale: 1.0e-3, rotate: {axis: [0, 0, 1], angle: 90},
            translate: [0.01, 0, 0]}
    material: {mu: 360, kappa: 1.0e4, rho: 1000}
    clamp:
      type: intersection
      of:
        - {type: surface, file: surfaces/cube_mm.stl, scale: 1.0e-3, rotate: {axis: [0, 0, 1], angle: 90}, translate: [0.01, 0, 0]}
        - {type: box, min: [-1, -1, -1], max: [1, 1, 0.002]}
    regions:
      - name: half
        shape: {type: surface, file: surfaces/cube_mm.stl, scale: 0.5e-3}
        material: {mu: 250, kappa: 2.0e3, rho: 1000}
