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
