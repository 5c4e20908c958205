# unit tests: cfg (INI reading, overrides, validation) and the plugin loader.

test('cfg_parse_validate',
  executable('test_cfg', 'test_cfg.c', dependencies : [mpsfsi_internal_dep]),
  suite : 'unit')

# Test plugins of a kind no real plugin has ('cfgtest'), one per refusal the
# loader must make, built into this folder (never into the real plugin folder).
cfgtest_variants = {
  'good' : [],
  'other' : [],
  'abimajor' : ['-DTP_MAJOR=(MPS_ABI_MAJOR+1)'],
  'abiminor' : ['-DTP_MINOR=(MPS_ABI_MINOR+1)'],
  'realsize' : ['-DTP_REAL_SIZE=4'],
  'descsize' : ['-DTP_DESC_DELTA=(-8)'],
  'nosym' : ['-DTP_NO_SYMBOL'],
  'liar' : ['-DTP_DESC_NAME=good'],
  'badschema' : ['-DTP_DEFAULT="99"'],
}
cfgtest_modules = []
foreach name, args : cfgtest_variants
  cfgtest_modules += shared_module('cfgtest_' + name, 'test_plugin.c',
    name_prefix : '',
    c_args : ['-DTP_KIND=cfgtest', '-DTP_NAME=' + name, '-DTP_KIND_NAME=cfgtest_' + name] + args,
    dependencies : [mpsfsi_dep],
    gnu_symbol_visibility : 'hidden')
endforeach
subdir('dup') # a second cfgtest_good.so in another folder

test('loader_refusals',
  executable('test_loader', 'test_loader.c', dependencies : [mpsfsi_internal_dep]),
  args : [meson.current_build_dir(), meson.current_build_dir() / 'dup'],
  depends : cfgtest_modules + cfgtest_dup_modules,
  suite : 'unit')
