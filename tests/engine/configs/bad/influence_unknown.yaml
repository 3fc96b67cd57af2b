# expect: pd.influence | conical
version: 1
fluid: {rho: 1000}
particles: {spacing: 0.001}
pd: {influence: linear}
bodies:
  - name: ball
    kind: static
    shape: {type: sphere, centre: [0, 0, 0], radius: 0.003}
