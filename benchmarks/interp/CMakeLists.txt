# benchmarks/interp: registered here
