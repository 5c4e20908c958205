# Install test: install the core into a temporary DESTDIR, build
# plugins/template out of tree against it via pkg-config, run a scene with the
# installed CLI (see install_template.py for the steps and the tolerance).
install_py = find_program('python3', required : false)
install_meson = find_program('meson', required : false)
if install_py.found() and install_meson.found()
  install_deps = [libmpsfsi, mpsfsi_exe]
  foreach name, mod : plugin_modules
    install_deps += mod
  endforeach
  test('install_template', install_py,
    args : [files('install_template.py'),
            '--build', meson.project_build_root(), '--source', meson.project_source_root(),
            '--prefix', get_option('prefix'), '--libdir', get_option('libdir'),
            '--bindir', get_option('bindir'), '--meson', install_meson.full_path()],
    depends : install_deps,
    suite : 'unit', timeout : 180)
endif
