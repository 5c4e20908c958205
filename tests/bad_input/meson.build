# bad_input: every file here is a scene with one mistake; its first line
# '; expect: FRAGMENT' is what the user must be told. check.sh runs `mpsfsi run`
# and `mpsfsi check` on it and asserts exit status 2, the fragment on stderr, no
# crash text and no half-written file. One test per file.

subdir('plugins_wrong_abi')

bad_input_sh = find_program('sh')
bad_input_check = files('check.sh')
bad_input_depends = [mpsfsi_exe, wrong_abi_module]
foreach k : plugin_modules.keys()
  bad_input_depends += plugin_modules[k]
endforeach
# Only the build's plugins (and [plugins] path) may be found, whatever the caller's environment.
bad_input_env = ['MPSFSI_PLUGIN_PATH=']

bad_input_files = [
  'bad_key_name',
  'bad_section_name',
  'bad_set_no_dot',
  'bad_set_no_equals',
  'bc_unknown_group',
  'bodies_overlap',
  'body_outside_domain',
  'bool_garbage',
  'coupling_without_solid',
  'csv_bad_row',
  'cutout_inverted',
  'cutout_not_rectangle',
  'domain_inverted',
  'domain_three_numbers',
  'dt_min_above_dt_max',
  'duplicate_key',
  'duplicate_key_case',
  'duplicate_section',
  'effect_typo',
  'empty_value',
  'end_time_negative',
  'fluid_amg_reuse_negative',
  'fluid_beta_negative',
  'fluid_beta_one',
  'fluid_negative_viscosity',
  'fluid_type_typo',
  'group_selects_nothing',
  'group_unknown_body',
  'header_trailing_text',
  'integrator_typo',
  'key_before_section',
  'malformed_line',
  'missing_csv',
  'missing_required_key',
  'missing_simulation',
  'no_bodies',
  'not_a_number',
  'plugin_path_missing',
  'probe_outside_domain',
  'probe_type_typo',
  'refine_and_spacing',
  'rho_zero',
  'role_typo',
  'role_without_type',
  'set_out_of_range',
  'set_unknown_key',
  'solid_E_zero',
  'solid_missing_nu',
  'solid_nu_half',
  'solid_nu_in_solid_section',
  'spacing_zero',
  'tank_as_fluid',
  'threads_not_int',
  'type_swap_set_typo',
  'unclosed_header',
  'unknown_key_no_guess',
  'unknown_key_typo',
  'unknown_section',
  'unterminated_quote',
]
foreach name : bad_input_files
  test('bad_input_' + name, bad_input_sh,
    args : [bad_input_check, mpsfsi_exe, files(name + '.ini')],
    depends : bad_input_depends, env : bad_input_env, suite : 'unit', timeout : 300)
endforeach

# A file configured with the absolute path of the wrong-ABI plugin folder.
wrong_abi_ini = configure_file(input : 'wrong_abi_plugin.ini.in', output : 'wrong_abi_plugin.ini',
  configuration : {'WRONG_ABI_DIR' : wrong_abi_dir})
test('bad_input_wrong_abi_plugin', bad_input_sh, args : [bad_input_check, mpsfsi_exe, wrong_abi_ini],
  depends : bad_input_depends, env : bad_input_env, suite : 'unit', timeout : 300)

# Positive controls: the unmutated scenes are valid, so each failure above is the mistake's.
foreach name : ['base_fluid', 'base_solid']
  test('bad_input_control_' + name, bad_input_sh,
    args : [bad_input_check, mpsfsi_exe, files('good' / name + '.ini'), '--good'],
    depends : bad_input_depends, env : bad_input_env, suite : 'unit', timeout : 300)
endforeach

# TYPE_SWAP: a scene written for one integrator runs with another by its type key alone.
test('type_swap_sets_aside', bad_input_sh, args : [files('type_swap.sh'), mpsfsi_exe, files('good' / 'type_swap.ini')],
  depends : bad_input_depends, env : bad_input_env, suite : 'unit', timeout : 300)
