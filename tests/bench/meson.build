# Benchmarks (meson benchmark()): timings only, never pass/fail on speed.
subdir('core')
subdir('fluid')
subdir('solid')
