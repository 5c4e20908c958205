# benchmarks: solid
