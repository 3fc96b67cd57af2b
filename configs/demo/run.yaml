# The main job (README): a static pillar and an oscillating paddle, both particle clouds with no PD solve,
# immersed by direct forcing in a lid-driven cavity at Re = 100 (pimpleFoam : tfsi-engine).
version: 1
run:
  name: demo
  output_dir: output
fluid:
  rho: 1000
particles:
  spacing: 0.01
forcing:
  sharpening: {type: power, exponent: 1.2}
bodies:
  - name: pillar
    kind: static
    shape: {type: box, min: [0.2, 0.2, 0.0], max: [0.3, 0.3, 0.01]}
  - name: paddle
    kind: prescribed
    shape: {type: box, min: [0.6, 0.4, 0.0], max: [0.64, 0.6, 0.01]}
    motion: {amplitude: [0.0, 0.2, 0.0], frequency: 0.5}
