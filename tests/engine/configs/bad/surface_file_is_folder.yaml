# expect: bodies[0].shape.file | is not a regular file
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/not_a_file.stl, scale: 1.0e-3}
