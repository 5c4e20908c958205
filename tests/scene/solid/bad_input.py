#!/usr/bin/env python3
"""Bad solid input must stop with exit code 2 and a message naming the
problem (the '; expect:' fragment on the first line of the INI)."""
import subprocess
import sys

exe, ini = sys.argv[1], sys.argv[2]
with open(ini) as f:
    expect = f.readline().split("expect:", 1)[1].strip()
r = subprocess.run([exe, "run", ini, "--out", sys.argv[3], "--quiet"], capture_output=True, text=True)
ok = r.returncode == 2 and expect in r.stderr
print(f"{'ok' if ok else 'FAIL'}: {ini} -> exit {r.returncode}, stderr: {r.stderr.strip()}")
sys.exit(0 if ok else 1)
