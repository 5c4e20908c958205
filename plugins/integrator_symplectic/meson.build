# integrator.symplectic: explicit sub-cycled velocity Verlet / symplectic Euler.
integrator_symplectic_src = files('symplectic.c', 'subcycle.c')
integrator_symplectic_deps = [m_dep]

# Free elastic body (spinning + translating): momenta and energy with the
# elastic model's own sources (no run loop needed).
integrator_symplectic_free_body = executable('test_free_body',
  files('tests/test_free_body.c', 'subcycle.c',
        '../solid_elastic/elastic.c'),
  include_directories : include_directories('.', '../solid_elastic'),
  dependencies : [mpsfsi_dep, omp_dep, m_dep])
test('symplectic_free_body', integrator_symplectic_free_body, suite : 'unit', timeout : 120)
