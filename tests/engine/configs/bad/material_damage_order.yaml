# expect: bodies[0].material.damage_break | greater than damage_onset
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.02}
bodies:
  - name: b
    kind: deformable
    material: {mu: 360, kappa: 1.0e4, rho: 1000, damage_onset: 1.5, damage_break: 1.2}
    shape: {type: box, min: [0, 0, 0], max: [1, 1, 1]}
