# Scene tests of the fluid.mps plugin: coarse versions of the validation cases
# (docs/validation-fluid.md; full resolution: tests/scene/fluid/validate.sh).
fluid_scene_deps = [plugin_modules['effect_gravity'], plugin_modules['fluid_mps']]
fluid_scene_env = ['OMP_NUM_THREADS=1']  # CI machines are shared: no spinning OpenMP threads
cfg_dir = meson.project_source_root() / 'configs'

test('fluid_hydrostatic', python3,
  args : [files('check_hydrostatic.py'), mpsfsi_exe, cfg_dir / 'hydrostatic.ini',
          meson.current_build_dir() / 'hydrostatic', '--set', 'simulation.spacing=0.025'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 300)

# Pressure noise of the default schemes (HS+ECS+HL+GC+DS) in still water, the
# quantity of the scheme table in docs/validation-fluid.md: std/mean of the
# y = 0.05 m probe over 1-4 s at d0 = 0.025 m (the config sets gc_wall = standard).
# Limit 5 %: measured 1.4 % after the free-surface and wall-GC fixes, 22 % before
# them (bursts); the limit leaves room for trajectories that differ between
# compilers (the noise is a chaotic quantity) and still fails on the burst defect.
test('fluid_hydrostatic_noise', python3,
  args : [files('check_hydrostatic.py'), mpsfsi_exe, cfg_dir / 'hydrostatic.ini',
          meson.current_build_dir() / 'hydrostatic_noise', '--settle', '1.0', '--min-time', '4.0',
          '--noise-max', '0.05', '--set', 'simulation.spacing=0.025', '--set', 'simulation.end_time=4.0'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 300)

# The standard scheme (NDD source, standard Laplacian and gradient, no HS/ECS/HL/GC/DS)
# with its own ingredients (relaxed source gamma = 0.2, free surface by beta alone,
# negative pressures set to 0, collision model) holds still water for 5 s at d0 = 0.025 m.
# Mean tolerance 3 % of rho g (H_s - y) instead of 1 %: its noise at the bottom probe is
# ~3 % of the mean per sample (scheme table, docs/validation-fluid.md), bursts are
# correlated over ~0.1 s, so the 2-5 s mean is uncertain by ~3 %/sqrt(30) = 0.6 %, and its
# surface rows carry a systematic offset of the NDD source (second row n/n0 = 0.998 pulls
# the surface down); before the fixes the run diverged at step 31 or lost a particle
# through the wall at 1.07 s, which this test catches (exit 1). Flat surface within 1 d0
# instead of 0.5 d0: its surface particles (p = 0) repel each other only through the
# collision model below 0.5 d, so single top particles ride up to ~half a diameter above
# their neighbours (measured 0.48 d0 at 5 s); a wave or a splash is more than 1 d0.
# Noise limit 10 % at the bottom probe (measured 3.25 % over 2-5 s; the noise is chaotic, so
# 3x): the free-surface defect (fs_aux = scan with this source) gave 19 % and gamma = 1 gave
# 83 % over 1-4 s (docs/validation-fluid.md), so a regression of either fails here.
test('fluid_hydrostatic_standard', python3,
  args : [files('check_hydrostatic.py'), mpsfsi_exe, cfg_dir / 'hydrostatic.ini',
          meson.current_build_dir() / 'hydrostatic_standard', '--mean-tol', '0.03', '--flat-tol', '1.0',
          '--noise-max', '0.10',
          '--set', 'simulation.spacing=0.025', '--set', 'simulation.end_time=5.0',
          '--set', 'fluid.source=standard', '--set', 'fluid.ecs=false', '--set', 'fluid.laplacian=standard',
          '--set', 'fluid.gradient=standard', '--set', 'fluid.ds=false',
          '--set', 'fluid.clamp_negative=true', '--set', 'fluid.collision=true'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 300)

test('fluid_dam_break_front', python3,
  args : [files('check_dam_break.py'), mpsfsi_exe, cfg_dir / 'dam_break.ini',
          meson.current_build_dir() / 'dam_break', '--spacings', '0.01', '0.005', '0.0025'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 400)

test('fluid_dam_break_impact', python3,
  args : [files('check_dam_break.py'), mpsfsi_exe, cfg_dir / 'dam_break.ini',
          meson.current_build_dir() / 'dam_break', '--impact', '0.005'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 300)

# The violent case with the standard scheme (NDD source, standard operators, collision model,
# negative pressures set to 0): no particle through a wall, pressures finite, through the
# impact and overturning (same assertions as fluid_dam_break_impact).
test('fluid_dam_break_impact_standard', python3,
  args : [files('check_dam_break.py'), mpsfsi_exe, cfg_dir / 'dam_break.ini',
          meson.current_build_dir() / 'dam_break_standard', '--impact', '0.005',
          '--set', 'fluid.source=standard', '--set', 'fluid.ecs=false', '--set', 'fluid.laplacian=standard',
          '--set', 'fluid.gradient=standard', '--set', 'fluid.ds=false',
          '--set', 'fluid.clamp_negative=true', '--set', 'fluid.collision=true'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 300)

# >= 20,000 steps of still water at d0 = 0.05 m with every enhanced scheme on.
test('fluid_stability_long', python3,
  args : [files('check_stability.py'), mpsfsi_exe, cfg_dir / 'hydrostatic.ini',
          meson.current_build_dir() / 'stability', '--min-steps', '20000',
          '--set', 'simulation.spacing=0.05', '--set', 'simulation.end_time=20.0',
          '--set', 'simulation.dt_max=1e-3', '--set', 'output.every=1.0'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 400)

test('fluid_bad_input', python3,
  args : [files('check_bad_input.py'), mpsfsi_exe, cfg_dir / 'hydrostatic.ini',
          meson.current_build_dir() / 'bad_input'],
  depends : fluid_scene_deps, suite : 'scene', timeout : 60)

# Lobovsky dam break, coarse (d0 = 10 mm, 1,800 fluid particles) to 0.36 s: front
# against the five-code consensus (full resolution 5 mm: validate.sh).
test('fluid_lobovsky_front', python3,
  args : [files('check_lobovsky.py'), mpsfsi_exe, cfg_dir / 'dam_break_lobovsky.ini',
          meson.current_build_dir() / 'lobovsky', '--tol', '0.06',
          '--set', 'simulation.spacing=0.01', '--set', 'simulation.end_time=0.36', '--set', 'output.every=0.1'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 300)

# Restart bit-identity with the AMG hierarchy kept across steps (amg_reuse): a coarse
# Lobovsky run (d0 = 10 mm) stopped at step 57, between two rebuilds and after the
# core's reordering of step 50, and restarted from its checkpoint ends identical.
test('fluid_restart_amg_reuse', python3,
  args : [files('check_restart.py'), mpsfsi_exe, cfg_dir / 'dam_break_lobovsky.ini',
          meson.current_build_dir() / 'restart_amg', '57',
          '--set', 'simulation.spacing=0.01', '--set', 'simulation.end_time=0.15',
          '--set', 'output.every=0.05', '--set', 'fluid.amg_reuse=10'],
  depends : fluid_scene_deps, env : fluid_scene_env, suite : 'scene', timeout : 120)

# The thread guard and thread-count independence (check_thread_guard.py): one thread, two
# threads with the guard off, and two threads beside a busy process per core (the guard
# reduces them to one) give the same probes.csv; the guard reports its reduction.
test('fluid_thread_guard', python3,
  args : [files('check_thread_guard.py'), mpsfsi_exe, cfg_dir / 'dam_break_lobovsky.ini',
          meson.current_build_dir() / 'thread_guard'],
  depends : fluid_scene_deps, suite : 'scene', timeout : 300)
