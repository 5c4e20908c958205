# scene tests: integrators (implicit Newmark, ARKODE) end to end through the CLI.
test('integrators_free_fall', python3,
  args : [files('check_free_fall.py'), mpsfsi_exe, meson.project_source_root() / 'configs/ballistic.ini',
          meson.current_build_dir() / 'free_fall'],
  depends : [plugin_modules['effect_gravity'], plugin_modules['integrator_newmark'],
             plugin_modules['integrator_arkode']],
  suite : 'scene', timeout : 180)

# Newmark on the coarse Gray plate (needs the elastic model).
if plugin_modules.has_key('solid_elastic')
  test('integrators_plate_newmark', python3,
    args : [files('check_plate.py'), mpsfsi_exe, meson.current_source_dir() / 'plate.ini',
            meson.current_build_dir() / 'plate'],
    depends : [plugin_modules['solid_elastic'], plugin_modules['integrator_newmark'],
               plugin_modules['integrator_symplectic']],
    suite : 'scene', timeout : 180)
endif
