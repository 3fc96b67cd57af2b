# expect: bodies[0].shape.file | missing required key 'file'
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, scale: 1.0e-3}
