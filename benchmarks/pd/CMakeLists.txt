# benchmarks/pd: registered here
