# Unit tests, one sub-folder per owner so parallel work does not collide.
unit_inc = include_directories('.')  # check.h, shared by the unit tests
subdir('core')
subdir('cfg')
subdir('io')
subdir('integrators')
