# expect: (root) | expected a map
- version: 1
- fluid: {rho: 1}
