# expect: bodies[0].shape.file | surface file not found
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/no_such_clot.stl, scale: 1.0e-3}
