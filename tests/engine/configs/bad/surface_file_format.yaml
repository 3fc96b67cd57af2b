# expect: bodies[0].shape.file | unknown surface format '.vtk' (allowed: .stl, .obj, .off, .ply)
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/cube.vtk, scale: 1.0e-3}
