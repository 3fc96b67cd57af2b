# expect: bodies[0].clamp | only allowed when kind is deformable
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
bodies:
  - name: post
    kind: static
    shape: {type: sphere, centre: [0, 0, 0], radius: 0.003}
    clamp: {type: box, min: [-1, -1, -1], max: [1, 0, 1]}
