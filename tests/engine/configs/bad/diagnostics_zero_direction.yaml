# expect: diagnostics.drag_direction | must be nonzero
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.1}
diagnostics: {reference_velocity: 1, reference_area: 2, drag_direction: [0, 0, 0]}
bodies:
  - {name: a, kind: static, shape: {type: box, min: [0,0,0], max: [1,1,1]}}
