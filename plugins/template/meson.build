# Out-of-tree build of the example plugin against an INSTALLED mpsfsi:
#
#   PKG_CONFIG_PATH=<prefix>/lib/<arch>/pkgconfig meson setup build
#   ninja -C build
#   # then in the scene:  [plugins] path = <this folder>/build
#
# This folder is not part of the mpsfsi build (plugins/meson.build does not
# list it); it is what a third party copies.
project('mpsfsi-effect-template', 'c',
  version : '1.0.0',
  license : 'MIT',
  meson_version : '>=0.60.0',
  default_options : ['c_std=c17', 'warning_level=3', 'buildtype=release'])

mpsfsi = dependency('mpsfsi')

# KIND_NAME.so with no 'lib' prefix: the loader looks for exactly that name.
# Hidden visibility: only the descriptor function (MPS_PLUGIN_EXPORT) is exported.
shared_module('effect_template', 'effect_template.c',
  name_prefix : '',
  name_suffix : 'so',
  dependencies : [mpsfsi],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : mpsfsi.get_variable(pkgconfig : 'plugindir'))
