# Conformance: one generic suite over every plugin of every kind.
all_plugins = []
foreach k, m : plugin_modules
  all_plugins += m
endforeach
test('plugin_descriptors', executable('test_plugin_descriptors', files('test_descriptors.c'),
       dependencies : [mpsfsi_internal_dep]),
     args : [build_plugin_dir, '@0@'.format(plugin_modules.keys().length())], depends : all_plugins, suite : 'conformance')
test('plugin_create_destroy', python3,
     args : [files('run_scenes.py'), mpsfsi_exe, build_plugin_dir, meson.current_source_dir() / 'scenes',
             meson.current_build_dir() / 'work'],
     depends : all_plugins, suite : 'conformance', timeout : 120)
test('config_reference_current', python3,
     args : [files('check_config_doc.py'), mpsfsi_exe, meson.project_source_root() / 'docs/config.md'],
     depends : all_plugins, suite : 'conformance')
