# expect: bodies | expected a list
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
bodies:
  name: b
