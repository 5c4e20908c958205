# coupling.pressure_integration: Hwang et al. (2014) pressure integration over
# each interface particle's surface, for comparison with the paper's scheme.
coupling_pressure_integration_src = files('pressure_integration.c',
  '../coupling_pressure_gradient/cpl_common.c')
coupling_pressure_integration_deps = [m_dep]
