# expect: bodies[0].shape.file | the surface is open: closing its 2 boundary loops would add
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: clot
    kind: static
    shape: {type: surface, file: surfaces/open_tube.stl, scale: 1.0e-3}
