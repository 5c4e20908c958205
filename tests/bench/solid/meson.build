# Benchmarks of the elastic solid: particle-steps/s on the Gray plate at two
# resolutions (timings only). -Dbench_full=true adds the yardstick run
# (H/d0 = 10, V_f = 0.05, 1 s: SPHinXsys 11.5 s, PySPH 532 s on this machine).
if 'solid_elastic' in plugin_modules and 'integrator_symplectic' in plugin_modules
  bench_solid_deps = [plugin_modules['solid_elastic'], plugin_modules['integrator_symplectic']]
  bench_plate_ini = meson.project_source_root() / 'configs/oscillating_plate.ini'
  foreach nh : ['10', '20']
    benchmark('solid_plate_h' + nh, python3,
      args : [files('plate_bench.py'), mpsfsi_exe, bench_plate_ini, meson.current_build_dir() / 'plate_h' + nh, nh, '0.05'],
      depends : bench_solid_deps, timeout : 300)
  endforeach
  if get_option('bench_full')
    benchmark('solid_plate_h10_1s', python3,
      args : [files('plate_bench.py'), mpsfsi_exe, bench_plate_ini, meson.current_build_dir() / 'plate_h10_1s', '10', '1.0'],
      depends : bench_solid_deps, timeout : 600)
  endif
endif
