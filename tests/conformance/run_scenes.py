#!/usr/bin/env python3
"""Conformance, part 2: every plugin is created and destroyed cleanly in a
minimal scene of its kind (`mpsfsi check` builds the scene, creates every
plugin, prints the resolved configuration and destroys them; under the
AddressSanitizer build this proves create/destroy leak- and error-free).

usage: run_scenes.py MPSFSI PLUGIN_DIR SCENE_DIR WORKDIR
scenes/KIND.ini holds a minimal scene with @TYPE@ where the plugin name goes.
A plugin whose kind has no scene template fails the suite: every kind must be
covered."""
import os, subprocess, sys

mpsfsi, plugdir, scenes, work = sys.argv[1:5]
os.makedirs(work, exist_ok=True)
plugins = sorted(f[:-3] for f in os.listdir(plugdir) if f.endswith(".so"))
passed = failed = 0
for p in plugins:
    kind, name = p.split("_", 1)
    tpl = os.path.join(scenes, kind + ".ini")
    if not os.path.exists(tpl):
        print(f"FAIL {kind}.{name}: no conformance scene {tpl}")
        failed += 1
        continue
    text = open(tpl).read().replace("@TYPE@", name)
    ini = os.path.join(work, f"{kind}_{name}.ini")
    open(ini, "w").write(text)
    r = subprocess.run([mpsfsi, "check", ini], capture_output=True, text=True)
    ok = r.returncode == 0 and f"plugin = {kind}.{name}" in r.stdout
    print(("ok   " if ok else "FAIL ") + f"{kind}.{name}" + ("" if ok else f": exit {r.returncode}\n{r.stderr}"))
    passed += ok
    failed += not ok
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed or passed == 0 else 0)
