"""Re-export of the shared snapshot reader tests/scene/mpsfsi_vtp.py."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from mpsfsi_vtp import find_pvd, read, read_pvd, read_vtp  # noqa: E402,F401
