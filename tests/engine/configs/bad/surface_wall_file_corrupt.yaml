# expect: walls[0].fluid_region.file | not a valid STL file
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
walls:
  - name: vessel
    fluid_region: {type: surface, file: surfaces/garbage.stl, scale: 1.0e-3}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/cube_mm.stl, scale: 1.0e-3}
