#!/usr/bin/env python3
"""docs/config.md must be exactly what `mpsfsi describe --markdown` prints
from the schemas in the code, so the reference can never drift from the code.
Regenerate with:  build/core/mpsfsi describe --markdown > docs/config.md"""
import os, subprocess, sys
mpsfsi, doc = sys.argv[1:3]
env = dict(os.environ, MPSFSI_PLUGIN_PATH="")
r = subprocess.run([mpsfsi, "describe", "--markdown"], capture_output=True, text=True, env=env)
if r.returncode != 0:
    sys.exit(f"FAIL: describe --markdown exited {r.returncode}: {r.stderr}")
have = open(doc).read() if os.path.exists(doc) else ""
if have != r.stdout:
    sys.exit(f"FAIL: {doc} is out of date; regenerate it with: {mpsfsi} describe --markdown > docs/config.md")
print(f"{doc} matches the schemas ({len(r.stdout.splitlines())} lines)")
print("1 passed, 0 failed")
