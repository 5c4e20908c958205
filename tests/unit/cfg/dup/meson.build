# The same plugin name as ../cfgtest_good.so, in a second folder: the loader must refuse the ambiguity.
cfgtest_dup_modules = [shared_module('cfgtest_good', '../test_plugin.c',
  name_prefix : '',
  c_args : ['-DTP_KIND=cfgtest', '-DTP_NAME=good', '-DTP_KIND_NAME=cfgtest_good'],
  dependencies : [mpsfsi_dep],
  gnu_symbol_visibility : 'hidden')]
