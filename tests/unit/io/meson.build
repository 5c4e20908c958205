# unit tests: io (files, VTP/PVD, JSON, checkpoint blobs). Each test creates its
# own folder under $TMPDIR and removes it when every check passes.
foreach t : ['file', 'vtp', 'json', 'blob']
  test('io_' + t, executable('test_io_' + t, 'test_io_' + t + '.c',
                             dependencies : [mpsfsi_internal_dep]),
       suite : 'unit', timeout : 60)
endforeach
