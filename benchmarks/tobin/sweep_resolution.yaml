# tfsi sweep spec: the resolution study of Q_det (issue 16) in the strength reading (adhesion_strength = k_a / 187),
# the Tobin ramp (51), matched particle spacing / cells per quarter circumference / axial cell size.
#   build/bin/tfsi sweep benchmarks/tobin/sweep_resolution.yaml --jobs 1
# Cost on 2 cores, 60 kPa: 3 / 10 / 56 (beside another run) minutes at d_p 0.8 / 0.5 / 0.4 mm (docs/validation.md, strength reading).
out: ../../build/benchmarks/tobin/sweep_resolution
jobs: 1
runner:
  command: "/usr/bin/python3 {repo}/benchmarks/tobin/tobin.py --ka {ka} --adhesion-reading strength --flow ramp --dp {dp} --n {n} --dx {dx} --courant 0.8 --t-end 1.0 --out {run_dir} --json {result}"
grid:
  ka: [40.0e3, 60.0e3, 80.0e3]
  "dp,n,dx": [[0.8e-3, 8, 1.0e-3], [0.5e-3, 14, 0.5e-3], [0.4e-3, 20, 0.4e-3]]
