# Scene tests: elastic wedge at 30 m/s (Scolan 2004) and the marine panels
# (Allen 2013), coarse versions of configs/elastic_wedge.ini, panel_sg.ini and
# panel_gm100.ini. Full resolution: tests/scene/wedge/validate.sh.
# The coarse scenes use the configs unchanged apart from resolution, a
# smaller tank (the runs stop while the wetted half-width is well inside it)
# and the PCG pressure solver (same solution, faster on these sizes).
wedge_deps = [plugin_modules['fluid_mps'], plugin_modules['solid_elastic'],
              plugin_modules['integrator_symplectic'], plugin_modules['coupling_pressure_gradient'],
              plugin_modules['coupling_pressure_integration']]
wedge_cfg = meson.project_source_root() / 'configs'
wedge_small = ['--set', 'simulation.spacing=0.01',
               '--set', 'body.water.origin=-0.6,-0.4', '--set', 'body.water.size=1.2,0.4',
               '--set', 'body.tank.origin=-0.6,-0.4', '--set', 'body.tank.size=1.2,0.4',
               '--set', 'simulation.end_time=9e-4', '--set', 'fluid.ppe_solver=pcg']
foreach cpl : ['pressure_gradient', 'pressure_integration']
  test('wedge_coarse_' + cpl, python3,
    args : [files('check_wedge.py'), mpsfsi_exe, wedge_cfg / 'elastic_wedge.ini',
            meson.current_build_dir() / 'wedge_' + cpl] + wedge_small + ['--set', 'coupling.type=' + cpl],
    depends : wedge_deps, suite : 'scene', timeout : 120)
endforeach

panel_small = ['--set', 'body.water.origin=-0.3,-0.15', '--set', 'body.water.size=0.6,0.15',
               '--set', 'body.tank.origin=-0.3,-0.15', '--set', 'body.tank.size=0.6,0.15',
               '--set', 'fluid.ppe_solver=pcg']
# SG at 4 m/s, delta/d0 = 3, to 4 ms (P1 is wetted at 2.6 ms); force window 1-3.5 ms.
test('panel_sg_coarse', python3,
  args : [files('check_panel.py'), mpsfsi_exe, wedge_cfg / 'panel_sg.ini',
          meson.current_build_dir() / 'panel_sg', '1e-3', '3.5e-3'] + panel_small +
         ['--set', 'simulation.end_time=4e-3', '--set', 'output.every=5e-4'],
  depends : wedge_deps, suite : 'scene', timeout : 120)
# GM100 at 1 m/s, delta/d0 = 3, to 15 ms (P1 is wetted at 10 ms); force window 4-13 ms.
test('panel_gm100_coarse', python3,
  args : [files('check_panel.py'), mpsfsi_exe, wedge_cfg / 'panel_gm100.ini',
          meson.current_build_dir() / 'panel_gm100', '4e-3', '13e-3'] + panel_small +
         ['--set', 'simulation.end_time=15e-3', '--set', 'output.every=1e-3'],
  depends : wedge_deps, suite : 'scene', timeout : 120)

foreach scene : ['elastic_wedge', 'panel_sg', 'panel_gm100']
  foreach case : ['overlap', 'probe', 'rest']
    test('slam_bad_' + case + '_' + scene, python3,
      args : [files('check_bad.py'), mpsfsi_exe, wedge_cfg / scene + '.ini', case],
      depends : wedge_deps, suite : 'scene', timeout : 30)
  endforeach
endforeach
