core_inc = include_directories('include', 'src')

core_src = files(
  'src/util.c', 'src/kernels.c', 'src/particles.c', 'src/neighbours.c',
  'src/cfg.c', 'src/loader.c',
  'src/io_file.c', 'src/io_vtp.c', 'src/io_json.c', 'src/io_blob.c',
  'src/schema.c', 'src/core.c', 'src/setup.c', 'src/scene.c', 'src/probes.c', 'src/run.c', 'src/threads.c')

conf = configuration_data()
conf.set_quoted('MPS_PLUGIN_DIR', plugin_dir)
conf.set_quoted('MPS_BUILD_PLUGIN_DIR', build_plugin_dir)
conf.set_quoted('MPS_BUILD_APP_DIR', meson.current_build_dir())
conf.set_quoted('MPS_VERSION', meson.project_version())
configure_file(output : 'mps_build_config.h', configuration : conf)

libmpsfsi = shared_library('mpsfsi', core_src,
  include_directories : [core_inc, include_directories('.')],
  dependencies : [m_dep, dl_dep, omp_dep, iniparser_dep],
  version : meson.project_version(),
  install : true)

mpsfsi_dep = declare_dependency(link_with : libmpsfsi,
  include_directories : include_directories('include'),
  dependencies : [m_dep, omp_dep])
# For tests of internal modules (cfg.h, io.h, loader.h).
mpsfsi_internal_dep = declare_dependency(link_with : libmpsfsi,
  include_directories : [core_inc, include_directories('.')],
  dependencies : [m_dep, omp_dep, iniparser_dep])

mpsfsi_exe = executable('mpsfsi', files('app/main.c'),
  include_directories : include_directories('.'),
  dependencies : [mpsfsi_internal_dep],
  install : true)

install_subdir('include/mpsfsi', install_dir : get_option('includedir'))
pkg = import('pkgconfig')
pkg.generate(libmpsfsi, name : 'mpsfsi', description : 'mpsfsi particle FSI framework core',
  subdirs : [''], variables : ['plugindir=${libdir}/mpsfsi/plugins'])
