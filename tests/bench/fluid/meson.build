# Benchmarks of fluid.mps (meson benchmark(): timings only, never a gate).
# Lobovsky dam break at ~5k, 20k and 80k fluid particles (d0 = 6, 3, 1.5 mm),
# 0.05 s of physical time, CHOLMOD and PCG. Record results in docs/performance-fluid.md.
benchmark('fluid_dam_break_speed', python3,
  args : [files('bench_dam_break.py'), mpsfsi_exe,
          meson.project_source_root() / 'configs/dam_break_lobovsky.ini',
          meson.current_build_dir() / 'dam_break'],
  depends : [plugin_modules['effect_gravity'], plugin_modules['fluid_mps']], timeout : 1800)
