# integrator.arkode: SUNDIALS ARKODE 6.4 (ARKStep), ERK or DIRK with KLU / SPGMR.
# The kernel (arkode_solver.c) is also compiled into tests/unit/integrators against a mock model.
integrator_arkode_kernel = files('arkode_solver.c')
integrator_arkode_inc = include_directories('.')
integrator_arkode_src = files('plugin.c') + integrator_arkode_kernel
integrator_arkode_deps = [sundials_dep, klu_dep]
