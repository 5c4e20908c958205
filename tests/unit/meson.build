# Unit tests, one sub-folder per owner so parallel work does not collide.
subdir('core')
subdir('cfg')
subdir('io')
subdir('integrators')
