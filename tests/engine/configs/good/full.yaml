# Every feature of schema v1.
version: 1
run:
  name: full-demo.1
  output_dir: out/particles
  output_interval: 0.05
  progress: plain
coupling:
  timeout_s: 120
  active_margin: 0.01
fluid:
  rho: 1060
particles:
  spacing: 0.002
  horizon_ratio: 3.5
forcing:
  sharpening: {type: tanh, width: 0.2, threshold: 0.4}
bodies:
  - name: wall
    kind: static
    shape: {type: box, min: [0, 0, 0], max: [1, 0.1, 0.5]}
  - name: post
    kind: static
    shape:
      type: cylinder
      base: [0.5, 0.5, 0]
      axis: [0, 0, 0.2]
      radius: 0.05
  - name: paddle
    kind: prescribed
    shape:
      type: union
      of:
        - type: intersection
          of:
            - {type: box, min: [0.1, 0.1, 0], max: [0.3, 0.2, 0.1]}
            - {type: sphere, centre: [0.2, 0.15, 0.05], radius: 0.09}
        - {type: sphere, centre: [0.4, 0.15, 0.05], radius: 0.03}
    motion:
      velocity: [0.1, 0, 0]
      amplitude: [0, 0.05, 0]
      frequency: 2
      phase: 1.5707963267948966
