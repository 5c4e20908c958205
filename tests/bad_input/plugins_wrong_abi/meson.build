# fluid_oldabi.so: a well-formed plugin descriptor built for plugin ABI major
# MPS_ABI_MAJOR - 1; the loader must refuse it when [plugins] path points here.
wrong_abi_module = shared_module('fluid_oldabi', '../../unit/cfg/test_plugin.c',
  name_prefix : '',
  c_args : ['-DTP_KIND=fluid', '-DTP_NAME=oldabi', '-DTP_KIND_NAME=fluid_oldabi', '-DTP_MAJOR=(MPS_ABI_MAJOR-1)'],
  dependencies : [mpsfsi_dep],
  gnu_symbol_visibility : 'hidden')
wrong_abi_dir = meson.current_build_dir()
