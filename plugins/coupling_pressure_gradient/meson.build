# coupling.pressure_gradient: the paper's coupling (load = -<grad p>/rho_S with
# the fluid's own gradient operator, plus the DS reaction). cpl_common.c is shared
# with coupling.pressure_integration.
coupling_pressure_gradient_src = files('pressure_gradient.c', 'cpl_common.c')
coupling_pressure_gradient_deps = [m_dep]
