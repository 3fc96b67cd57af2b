# expect: (root) | 2 YAML documents
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.02}
bodies:
  - {name: b, kind: static, shape: {type: sphere, centre: [0, 0, 0], radius: 1}}
---
version: 1
