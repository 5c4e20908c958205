# Benchmarks (meson benchmark()): timings only, never pass/fail on speed.
subdir('fluid')
subdir('solid')
