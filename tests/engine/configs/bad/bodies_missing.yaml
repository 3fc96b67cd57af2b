# expect: bodies | missing required key 'bodies'
version: 1
fluid:
  rho: 1000
particles:
  spacing: 0.02
