# Every plugin lives in plugins/KIND_NAME/ with a meson.build that defines
#   KIND_NAME_src  (files), and optionally KIND_NAME_deps (list of dependencies)
#   and KIND_NAME_tests (a list of [name, source-files, suite] test triples is NOT
#   used; plugins register their own tests in their meson.build after the module
#   exists, via the variable plugin_modules[KIND_NAME]).
# All modules are built into this one build folder (build/plugins/) so the CLI
# run from the build tree finds them.
fs = import('fs')
plugin_names = [
  'effect_gravity',
  'integrator_symplectic',
  'integrator_newmark',
  'integrator_arkode',
  'solid_elastic',
  'fluid_mps',
  'coupling_pressure_gradient',
  'coupling_pressure_integration',
  'refine_multires',
]
plugin_modules = {}
foreach pn : plugin_names
  if fs.exists(pn / 'meson.build')
    subdir(pn)
    plugin_modules += {pn : shared_module(pn, get_variable(pn + '_src'),
      name_prefix : '',
      include_directories : include_directories('.'),
      dependencies : [mpsfsi_dep] + get_variable(pn + '_deps', []),
      gnu_symbol_visibility : 'hidden',
      install : true, install_dir : plugin_dir)}
  endif
endforeach
