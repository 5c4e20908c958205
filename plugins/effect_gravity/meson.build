effect_gravity_src = files('gravity.c')
