# Core end-to-end scenes (no fluid).
test('ballistic_cloud', python3,
  args : [files('check_ballistic.py'), mpsfsi_exe, meson.project_source_root() / 'configs/ballistic.ini',
          meson.current_build_dir() / 'ballistic'],
  depends : [plugin_modules['effect_gravity'], plugin_modules['integrator_symplectic']],
  suite : 'scene', timeout : 120)
test('csv_cloud', python3,
  args : [files('check_csv.py'), mpsfsi_exe, meson.current_source_dir() / 'csv_cloud.ini',
          meson.current_build_dir() / 'csv_cloud'],
  depends : [plugin_modules['integrator_symplectic']], suite : 'scene', timeout : 60)
# Thread-count independence on a fluid scene (exercises the parallel loops of the
# core and of fluid.mps), coarse and short.
if plugin_modules.has_key('fluid_mps')
  test('threads_independent_hydrostatic', python3,
    args : [files('check_threads.py'), mpsfsi_exe, meson.project_source_root() / 'configs/hydrostatic.ini',
            meson.current_build_dir() / 'threads_hs', '--set', 'simulation.spacing=0.05',
            '--set', 'simulation.end_time=0.2'],
    depends : [plugin_modules['effect_gravity'], plugin_modules['fluid_mps']], suite : 'scene', timeout : 120)
endif

# Numerical failure: a test-only plugin injects NaN; the run must stop with a diagnosis.
fault_module = shared_module('effect_fault', files('fault_plugin.c'), name_prefix : '',
  dependencies : [mpsfsi_dep], gnu_symbol_visibility : 'hidden')
fault_conf = configuration_data()
fault_conf.set('FAULT_DIR', meson.current_build_dir())
fault_ini = configure_file(input : 'fault.ini.in', output : 'fault.ini', configuration : fault_conf)
test('numerical_failure_diagnosis', python3,
  args : [files('check_fault.py'), mpsfsi_exe, fault_ini, meson.current_build_dir() / 'fault_out'],
  depends : [fault_module, plugin_modules['effect_gravity'], plugin_modules['integrator_symplectic']],
  suite : 'scene', timeout : 60)
