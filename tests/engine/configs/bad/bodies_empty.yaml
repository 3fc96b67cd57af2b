# expect: bodies | at least 1
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies: []
