# scene tests: the two coupling plugins (momentum consistency, bad input,
# interpenetration, elastic gate). Full resolution: validate.sh (not in CI).
coupling_depends = [plugin_modules['effect_gravity'], plugin_modules['fluid_mps'],
                    plugin_modules['solid_elastic'], plugin_modules['integrator_symplectic'],
                    plugin_modules['integrator_newmark'], plugin_modules['integrator_arkode'],
                    plugin_modules['coupling_pressure_gradient'],
                    plugin_modules['coupling_pressure_integration']]
coupling_env = ['MPSFSI_PLUGIN_PATH=', 'OMP_NUM_THREADS=1']

foreach v : ['gradient_symplectic', 'integration_symplectic', 'gradient_newmark', 'gradient_arkode']
  test('coupling_plate_' + v, python3,
    args : [files('check_plate.py'), mpsfsi_exe, meson.project_source_root() / 'configs/plate_under_water.ini',
            meson.current_build_dir() / 'plate', v],
    depends : coupling_depends, env : coupling_env, suite : 'scene', timeout : 240)
endforeach

test('coupling_errors', python3,
  args : [files('check_errors.py'), mpsfsi_exe, files('penetration.ini'), meson.current_build_dir() / 'errors'],
  depends : coupling_depends, env : coupling_env, suite : 'scene', timeout : 120)

test('coupling_drop_momentum', python3,
  args : [files('check_drop.py'), mpsfsi_exe, files('drop_on_plate.ini'), meson.current_build_dir() / 'drop'],
  depends : coupling_depends, env : coupling_env, suite : 'scene', timeout : 120)

test('coupling_dt_momentum', python3,
  args : [files('check_dt_momentum.py'), mpsfsi_exe, files('rigid_wedge.ini'), meson.current_build_dir() / 'dt_momentum'],
  depends : coupling_depends, env : coupling_env, suite : 'scene', timeout : 120)

test('coupling_small_step_filter', python3,
  args : [files('check_small_step_filter.py'), mpsfsi_exe, meson.project_source_root() / 'configs/elastic_wedge.ini',
          meson.current_build_dir() / 'small_step_filter'],
  depends : coupling_depends, env : coupling_env, suite : 'scene', timeout : 120)

test('coupling_elastic_gate', python3,
  args : [files('check_gate.py'), mpsfsi_exe, meson.project_source_root() / 'configs/elastic_gate.ini',
          meson.current_build_dir() / 'gate',
          '/work/shared/refdata/elastic_gate/fsietvf_ng_2020_elastic_dam_break_x_displacement_antoci_2007_experiment.csv'],
  depends : coupling_depends, env : coupling_env, suite : 'scene', timeout : 300)

# The interpolated sub-step load (integrator.symplectic load = linear) keeps the
# previous load in the checkpoint: the coarse gate (d0 = 2.5 mm) stopped at step 40
# and restarted ends with byte-identical probes.
test('coupling_restart_load_linear', python3,
  args : [files('check_restart_load.py'), mpsfsi_exe, meson.project_source_root() / 'configs/elastic_gate.ini',
          meson.current_build_dir() / 'restart_load', '40',
          '--set', 'simulation.spacing=0.0025', '--set', 'simulation.end_time=0.03',
          '--set', 'output.every=1', '--set', 'solid.integrator.load=linear'],
  depends : coupling_depends, env : coupling_env, suite : 'scene', timeout : 120)

# Added-mass stability (docs/theory-coupling.md section 10): a light plate under
# water that the staggered scheme cannot hold and the sub-iterations can.
test('coupling_light_plate_aitken', python3,
  args : [files('check_light_plate.py'), mpsfsi_exe, meson.project_source_root() / 'configs/plate_under_water.ini',
          meson.current_build_dir() / 'light_plate'],
  depends : coupling_depends, env : coupling_env, suite : 'scene', timeout : 300)
