project('mpsfsi', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>=1.0.0',
  default_options : ['c_std=c17', 'warning_level=3', 'buildtype=release', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
add_project_arguments('-D_GNU_SOURCE', '-Wshadow', '-Wno-unused-parameter', language : 'c')

m_dep = cc.find_library('m')
dl_dep = cc.find_library('dl')
omp_dep = dependency('openmp', required : false)
iniparser_dep = declare_dependency(
  dependencies : cc.find_library('iniparser'),
  include_directories : include_directories('/usr/include/iniparser'))

# SuiteSparse and SUNDIALS ship no pkg-config files on Debian 12: find them directly.
ss_inc = include_directories('/usr/include/suitesparse')
cholmod_dep = declare_dependency(dependencies : [cc.find_library('cholmod'), cc.find_library('suitesparseconfig')],
                                 include_directories : ss_inc)
klu_dep = declare_dependency(dependencies : [cc.find_library('klu'), cc.find_library('amd'),
                                             cc.find_library('colamd'), cc.find_library('btf')],
                             include_directories : ss_inc)
sundials_dep = declare_dependency(dependencies : [
  cc.find_library('sundials_arkode'), cc.find_library('sundials_nvecserial'),
  cc.find_library('sundials_sunmatrixsparse'), cc.find_library('sundials_sunlinsolklu'),
  cc.find_library('sundials_sunlinsolspgmr'), cc.find_library('sundials_sunlinsolpcg'),
  cc.find_library('sundials_sunnonlinsolnewton'),
  cc.find_library('sundials_nvecmanyvector')])

plugin_dir = get_option('prefix') / get_option('libdir') / 'mpsfsi' / 'plugins'
build_plugin_dir = meson.current_build_dir() / 'plugins'

subdir('core')
subdir('plugins')
subdir('tests')
