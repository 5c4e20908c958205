# Scene tests: elastic wedge at 30 m/s (Scolan 2004) and the marine panels
# (Allen 2013), coarse versions of configs/elastic_wedge.ini, panel_sg.ini and
# panel_gm100.ini. Full resolution: tests/scene/wedge/validate.sh.
# The coarse scenes use the configs unchanged apart from resolution, a
# smaller tank (the runs stop while the wetted half-width is well inside it;
# for the panels a tank measured not to block at these times, below)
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
# The wedge's structure alone under a uniform load against a clamped-clamped beam,
# at delta/d0 = 3, 4, 5 (the config's supports and shape; under 10 s).
test('wedge_structure_static', python3,
  args : [files('check_wedge_static.py'), mpsfsi_exe, wedge_cfg / 'elastic_wedge.ini',
          meson.current_build_dir() / 'wedge_static'],
  depends : [plugin_modules['solid_elastic'], plugin_modules['integrator_symplectic'],
             plugin_modules['effect_gravity']], suite : 'scene', timeout : 120)
# The same with the fluid under the keel twice as fine (configs/elastic_wedge.ini's
# [body.keel_water] refine = 2: a fluid-fluid resolution interface under impact), at the
# paper's Courant 0.2 as the config's comment says for the refined block;
# check_wedge.py's coarse tolerances, unchanged (the refined keel pressure is nearer
# Wagner's, docs/validation-wedge.md).
test('wedge_coarse_refined_keel', python3,
  args : [files('check_wedge.py'), mpsfsi_exe, wedge_cfg / 'elastic_wedge.ini',
          meson.current_build_dir() / 'wedge_refined'] + wedge_small + ['--set', 'body.keel_water.refine=2',
          '--set', 'fluid.courant=0.2'],
  depends : wedge_deps, suite : 'scene', timeout : 120)

# The panel tests' tank: 1.6 m x 0.4 m at delta/d0 = 2 (coarse). At 4 m/s and
# delta/d0 = 2 the force on the SG panel over 1-6 ms in this tank is within 3%
# of a 3.0 m x 0.6 m tank's (docs/validation-panels.md, "Tank blockage"): at
# these early times (wetted half-width below 0.17 m) it does not block the flow.
# The former 0.6 m x 0.15 m tank did (SG 0.71, GM100 1.15 of Wagner's load).
panel_tank = ['--set', 'body.water.origin=-0.8,-0.4', '--set', 'body.water.size=1.6,0.4',
              '--set', 'body.tank.origin=-0.8,-0.4', '--set', 'body.tank.size=1.6,0.4',
              '--set', 'fluid.ppe_solver=pcg']
# SG at 4 m/s, delta/d0 = 2 (d0 = 4.75 mm, 28,308 fluid), to 6 ms (P1 is wetted
# between Wagner's 2.56 ms and von Karman's 4.02 ms); force window 3.5-5.8 ms:
# the keel flange (A9) shields the panel's face up to x = 75 mm, which von
# Karman's c passes at 3.3 ms (check_panel.py, assertion 2).
test('panel_sg_coarse', python3,
  args : [files('check_panel.py'), mpsfsi_exe, wedge_cfg / 'panel_sg.ini',
          meson.current_build_dir() / 'panel_sg', '3.5e-3', '5.8e-3', 'flange'] + panel_tank +
         ['--set', 'simulation.spacing=0.00475', '--set', 'simulation.end_time=6e-3',
          '--set', 'output.every=5e-4'],
  depends : wedge_deps, suite : 'scene', timeout : 240)
# GM100 at 1 m/s, delta/d0 = 3 (the config's d0 = 4.67 mm, 29,498 fluid), to 15 ms
# (P1 is wetted after Wagner's 10.0 ms); force window 4-13 ms. delta/d0 = 2 is
# too coarse here: at 1 m/s the keel is only 0.6-1.9 d0 deep in the window (its
# force, 0.38 x Wagner, is 3.5x below delta/d0 = 3's). fmax = 1.6: this config's
# compressible PPE (sound_speed = 100 m/s, docs/validation-panels.md) overloads
# the panel early - 1.35 x Wagner over 4-13 ms in the 3.0 m x 0.6 m tank and
# 1.32 in this one (2026-12-14) - so Wagner's incompressible upper bound does not
# apply; 1.6 guards against a growing overload (an added-mass instability
# reaches 10-100x), it is not a validation.
test('panel_gm100_coarse', python3,
  args : [files('check_panel.py'), mpsfsi_exe, wedge_cfg / 'panel_gm100.ini',
          meson.current_build_dir() / 'panel_gm100', '4e-3', '13e-3', 'fmax=1.6'] + panel_tank +
         ['--set', 'simulation.end_time=15e-3', '--set', 'output.every=1e-3'],
  depends : wedge_deps, suite : 'scene', timeout : 240)

# GM100 with the paper's incompressible PPE (sound_speed = 0): the light panel
# (rho_s / rho_f = 0.52) held by interface sub-iterations on its mean velocity
# ([coupling] added_mass = aitken, docs/theory-coupling.md section 10), at
# delta/d0 = 2 (d0 = 7 mm) to 25 ms, dt_max 5e-5; force window 13-25 ms (P1
# wetted after Wagner's 10.0 ms). Measured 2026-12-15: 0.62 x Wagner, largest
# structure speed 0.38 m/s, 26 s. The same run with the staggered scheme
# (added_mass = none) fails it: the P1 pressure is still rising at 25 ms
# (57 kPa, its step-to-step alternation 2.8 -> 11.5 kPa over 15-20 / 20-25 ms).
test('panel_gm100_incompressible_coarse', python3,
  args : [files('check_panel.py'), mpsfsi_exe, wedge_cfg / 'panel_gm100.ini',
          meson.current_build_dir() / 'panel_gm100_incompressible', '13e-3', '25e-3'] + panel_tank +
         ['--set', 'simulation.spacing=0.007', '--set', 'fluid.sound_speed=0',
          '--set', 'coupling.added_mass=aitken', '--set', 'simulation.dt_max=5e-5',
          '--set', 'simulation.end_time=25e-3', '--set', 'output.every=1e-3'],
  depends : wedge_deps, suite : 'scene', timeout : 240)

foreach scene : ['elastic_wedge', 'panel_sg', 'panel_gm100']
  foreach case : ['overlap', 'probe', 'rest']
    test('slam_bad_' + case + '_' + scene, python3,
      args : [files('check_bad.py'), mpsfsi_exe, wedge_cfg / scene + '.ini', case],
      depends : wedge_deps, suite : 'scene', timeout : 30)
  endforeach
endforeach
