# scene tests: fluid and structure particles of different diameters (fluid multires,
# docs/theory-multiresolution.md). Coarse, seconds each; the SG panel series with
# d_F/d_S = 1 ... 2.5 is scripted in validate.sh (not in CI).
mr_depends = [plugin_modules['effect_gravity'], plugin_modules['fluid_mps'],
              plugin_modules['solid_elastic'], plugin_modules['integrator_symplectic'],
              plugin_modules['coupling_pressure_gradient']]
mr_env = ['MPSFSI_PLUGIN_PATH=', 'OMP_NUM_THREADS=1']

# still water on a clamped plate twice as fine as the water: net force = its weight
test('multires_plate_under_water', python3,
  args : [files('check_mr_plate.py'), mpsfsi_exe, meson.project_source_root() / 'configs/plate_under_water.ini',
          meson.current_build_dir() / 'plate'],
  depends : mr_depends, env : mr_env, suite : 'scene', timeout : 240)

# still water in a tank whose walls are twice as fine as the water: the hydrostatic
# checker of tests/scene/fluid with its own 1 % tolerance (with multires = off this
# run fails: the surface rose to 0.57 m and the run stopped at 3.7 s)
test('multires_hydrostatic_fine_wall', python3,
  args : [meson.project_source_root() / 'tests/scene/fluid/check_hydrostatic.py', mpsfsi_exe,
          meson.project_source_root() / 'configs/hydrostatic.ini', meson.current_build_dir() / 'hydrostatic',
          '--set', 'simulation.spacing=0.025', '--set', 'body.tank.spacing=0.0125',
          '--set', 'fluid.multires=volume', '--set', 'simulation.threads=1'],
  depends : mr_depends, env : mr_env, suite : 'scene', timeout : 240)

# still water in which a block of the water is twice as fine as the rest (two
# fluid bodies: [body.water] with a cutout, [body.fine] with refine = 2; the
# local refinement that configs/elastic_wedge.ini offers under the keel). The
# hydrostatic checker with a 2 % mean tolerance instead of 1 %: the fluid-fluid
# interface raises the pressure noise at the bottom probe to 9-11 % of its mean
# (1.2 % in one resolution), and the 4 s means of two runs of the same scene
# with CHOLMOD and with PCG (same equations to pcg_tol, chaotic particle
# motion) differ by 0.6 % at y = 0.25 m, so 1 % is within the scatter of the
# mean; 2 % is three times that scatter. With multires = off this run fails
# (the time step collapses at 2.9 s), measured 2026-12-15.
test('multires_hydrostatic_fine_block', python3,
  args : [meson.project_source_root() / 'tests/scene/fluid/check_hydrostatic.py', mpsfsi_exe,
          meson.project_source_root() / 'configs/hydrostatic.ini', meson.current_build_dir() / 'hydrostatic_block',
          '--mean-tol', '0.02',
          '--set', 'simulation.spacing=0.025', '--set', 'simulation.threads=1', '--set', 'fluid.ppe_solver=pcg',
          '--set', 'body.water.cutout=0.3,0.1,0.7,0.3',
          '--set', 'body.fine.role=fluid', '--set', 'body.fine.shape=rectangle',
          '--set', 'body.fine.origin=0.3,0.1', '--set', 'body.fine.size=0.4,0.2', '--set', 'body.fine.refine=2'],
  depends : mr_depends, env : mr_env, suite : 'scene', timeout : 240)
