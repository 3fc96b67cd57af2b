# expect: bodies[0].shape.file | announces 12 triangles, i.e. 684 bytes, but the file has 654 (truncated or corrupt)
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/truncated.stl, scale: 1.0e-3}
