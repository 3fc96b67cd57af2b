# tfsi sweep spec (engine/launcher/tfsi_sweep.py): the Tobin ramp (51) with the paper's k_a in the strength reading
# (issue 16: each value K is given to the engine as adhesion_strength = K / 187), at d_p 0.8 mm (5,760 cells).
#   build/bin/tfsi sweep benchmarks/tobin/sweep_strength.yaml            # the 40 / 60 / 80 kPa grid
#   build/bin/tfsi sweep benchmarks/tobin/sweep_strength.yaml --find     # the k_a (paper reading) that detaches at 5 L/min
# Runs and summary in build/benchmarks/tobin/sweep_strength (finished runs are kept; rerun to resume).
out: ../../build/benchmarks/tobin/sweep_strength
jobs: 1                      # each run is 1 fluid + 1 engine rank: one at a time on a 2-core machine
runner:
  command: "/usr/bin/python3 {repo}/benchmarks/tobin/tobin.py --ka {ka} --adhesion-reading strength --flow ramp --dp {dp} --n {n} --dx {dx} --courant 0.8 --t-end 1.0 --out {run_dir} --json {result}"
grid:
  ka: [40.0e3, 60.0e3, 80.0e3]
  dp: [0.8e-3]
  n: [8]
  dx: [1.0e-3]
find:
  key: ka
  lo: 20.0e3
  hi: 120.0e3
  target: 5.0
  tol: 0.2
  max_runs: 8
  log: true
