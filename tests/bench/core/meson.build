benchmark('core_neighbours', executable('bench_core_neighbours', files('bench_neighbours.c'),
  dependencies : [mpsfsi_dep, omp_dep]), suite : 'bench', timeout : 300)
