# Core end-to-end scenes (no fluid).
test('ballistic_cloud', python3,
  args : [files('check_ballistic.py'), mpsfsi_exe, meson.project_source_root() / 'configs/ballistic.ini',
          meson.current_build_dir() / 'ballistic'],
  depends : [plugin_modules['effect_gravity'], plugin_modules['integrator_symplectic']],
  suite : 'scene', timeout : 120)
