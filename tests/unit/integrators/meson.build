# Unit tests of the solid integrators' numerical kernels against a mock
# solid.model with closed-form solutions (no core run loop needed).
integ_mock = files('mock_model.c')
test_newmark_exe = executable('test_newmark', ['test_newmark.c', integ_mock, integrator_newmark_kernel],
  include_directories : [integrator_newmark_inc, unit_inc],
  dependencies : [mpsfsi_dep, klu_dep, m_dep])
test('integrators_newmark', test_newmark_exe, suite : 'unit', timeout : 60)
test_arkode_exe = executable('test_arkode', ['test_arkode.c', integ_mock, integrator_arkode_kernel],
  include_directories : [integrator_arkode_inc, unit_inc],
  dependencies : [mpsfsi_dep, sundials_dep, klu_dep, m_dep])
test('integrators_arkode', test_arkode_exe, suite : 'unit', timeout : 60)
