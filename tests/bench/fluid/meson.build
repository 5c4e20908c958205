# benchmarks: fluid
