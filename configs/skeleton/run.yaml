# Walking skeleton: a prescribed-motion box (no PD solve) immersed in a lid-driven cavity.
version: 1
run:
  name: skeleton
  output_dir: output
fluid:
  rho: 1000
particles:
  spacing: 0.025
bodies:
  - name: block
    kind: prescribed
    shape: {type: box, min: [0.35, 0.3, 0.0], max: [0.55, 0.5, 0.025]}
    motion: {velocity: [0.1, 0.05, 0.0]}
