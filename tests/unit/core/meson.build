# Core unit tests.
foreach t : ['kernels', 'neighbours', 'particles']
  test('core_' + t, executable('test_core_' + t, files('test_' + t + '.c'),
         include_directories : unit_inc, dependencies : [mpsfsi_dep, omp_dep]),
       suite : 'unit')
endforeach

test('core_threads', executable('test_core_threads', files('test_threads.c'),
       include_directories : unit_inc, dependencies : [mpsfsi_internal_dep]),
     suite : 'unit')
