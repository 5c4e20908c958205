# integrator.newmark: implicit Newmark-beta, Newton + SuiteSparse KLU.
# The kernel (newmark.c) is also compiled into tests/unit/integrators against a mock model.
integrator_newmark_kernel = files('newmark.c')
integrator_newmark_inc = include_directories('.')
integrator_newmark_src = files('plugin.c') + integrator_newmark_kernel
integrator_newmark_deps = [klu_dep, omp_dep]
