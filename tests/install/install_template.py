#!/usr/bin/env python3
"""Install test: the core installs, a third-party plugin builds against the
installed copy through pkg-config, and the installed CLI runs it.

Steps
 1. `meson install --destdir TMP/root` of this build (nothing leaves TMP).
 2. Copy mpsfsi.pc with its prefix pointed into TMP/root (a DESTDIR install
    keeps the configured prefix in the .pc file).
 3. Configure and build plugins/template OUT OF TREE with PKG_CONFIG_PATH
    pointing at that copy (-Dwerror=true: the template must build clean).
 4. `mpsfsi plugins` of the installed CLI with MPSFSI_PLUGIN_PATH naming the
    template build lists effect.template.
 5. Run a one-particle-block scene with [effect.template] (found through
    [plugins] path) and the installed symplectic integrator; compare probe
    velocity with the closed form v(t) = v0 exp(-c t).

Exit 0 pass, 1 fail, 77 skip (meson's skip code) when a tool is missing.
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile

C = 2.0        # drag rate [1/s]
V0 = 1.0       # initial velocity [m/s]
DT = 1e-3      # outer step [s] (dt_max; the template allows 0.5/c = 0.25 s)
T_END = 1.0    # [s]: v drops to exp(-2) = 0.135 v0, far from "no drag" (1.0)

SCENE = """\
; free solid block with the template drag only (no solid model, no gravity)
[simulation]
end_time = {t_end}
spacing = 0.01
dt_max = {dt}
domain = -1 -1 2 1

[plugins]
path = {plugin_dir}

[body.block]
role = solid
shape = rectangle
origin = 0 0
size = 0.03 0.03
velocity = {v0} 0

[solid.integrator]
type = symplectic

[effect.template]
c = {c}
roles = solid

[probe.v]
type = point
quantity = vel_x
at = 0.015 0.015
body = block

[output]
snapshots = false
"""


def run(cmd, env=None, cwd=None):
    print("+", " ".join(cmd), flush=True)
    p = subprocess.run(cmd, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       universal_newlines=True)
    print(p.stdout, end="", flush=True)
    return p


def fail(msg):
    print("FAIL:", msg, flush=True)
    sys.exit(1)


def pc_copy(root, prefix, libdir, dest):
    """mpsfsi.pc with prefix= moved under the DESTDIR root."""
    src = os.path.join(root + prefix, libdir, "pkgconfig", "mpsfsi.pc")
    if not os.path.isfile(src):
        fail("installed tree has no %s" % src)
    os.makedirs(dest, exist_ok=True)
    lines = []
    with open(src) as f:
        for line in f:
            if line.startswith("prefix="):
                line = "prefix=" + root + prefix + "\n"
            lines.append(line)
    with open(os.path.join(dest, "mpsfsi.pc"), "w") as f:
        f.writelines(lines)


def tolerance(t):
    """Allowed |v/v0 - exp(-c t)|.

    The free-particle integrator is first order for this force: symplectic
    Euler gives v_n = v0 (1 - c dt)^n, i.e. ln(v/v0) = -c t - c^2 t dt / 2 + O(dt^2),
    a relative global error c^2 t dt / 2. We allow twice that (the sign and
    constant of the leading term depend on where the integrator evaluates the
    force) plus c dt for a possible one-step offset between the probe's time
    stamp and the state it samples. At t = 1 s: 6e-3 relative, while a missing
    drag is off by 0.86 and a doubled one by 0.12."""
    return math.exp(-C * t) * (C * C * t * DT + C * DT) + 1e-12


def check_probes(path):
    if not os.path.isfile(path):
        fail("no probes.csv written (%s)" % path)
    with open(path) as f:
        rows = list(csv.reader(f))
    head = [h.strip() for h in rows[0]]
    if "t" not in head or "v" not in head:
        fail("probes.csv header %s lacks 't' and 'v'" % head)
    it, iv = head.index("t"), head.index("v")
    worst, n, t_last = 0.0, 0, 0.0
    for r in rows[1:]:
        if not r:
            continue
        t, v = float(r[it]), float(r[iv])
        err = abs(v / V0 - math.exp(-C * t))
        if err > tolerance(t):
            fail("t = %.6g: v = %.10g, closed form %.10g, |error| %.3g > tolerance %.3g"
                 % (t, v, V0 * math.exp(-C * t), err, tolerance(t)))
        worst = max(worst, err / tolerance(t))
        n += 1
        t_last = t
    if n < 10 or t_last < T_END - 2 * DT:
        fail("probes.csv has %d rows up to t = %g; expected samples up to %g" % (n, t_last, T_END))
    print("closed form v0 exp(-c t) matched at %d samples, t <= %g s; worst error %.2f of the tolerance"
          % (n, t_last, worst))


def main():
    ap = argparse.ArgumentParser()
    for a in ("build", "source", "prefix", "libdir", "bindir", "meson"):
        ap.add_argument("--" + a, required=True)
    a = ap.parse_args()
    for tool in ("pkg-config", "ninja"):
        if not shutil.which(tool):
            print("SKIP: %s not found" % tool)
            return 77
    tmp = tempfile.mkdtemp(prefix="mpsfsi_install_")
    root = os.path.join(tmp, "root")
    if run([a.meson, "install", "-C", a.build, "--destdir", root, "--no-rebuild", "--quiet"]).returncode:
        fail("meson install failed")
    libdir = a.libdir if os.path.isabs(a.libdir) else os.path.join(a.prefix, a.libdir)
    libdir_rel = os.path.relpath(libdir, a.prefix)
    pc_copy(root, a.prefix, libdir_rel, os.path.join(tmp, "pc"))

    env = dict(os.environ)
    env["PKG_CONFIG_PATH"] = os.path.join(tmp, "pc")
    tpl_build = os.path.join(tmp, "template-build")
    if run([a.meson, "setup", tpl_build, os.path.join(a.source, "plugins", "template"),
            "-Dwerror=true"], env=env).returncode:
        fail("out-of-tree configure of plugins/template failed")
    if run(["ninja", "-C", tpl_build], env=env).returncode:
        fail("out-of-tree build of plugins/template failed")
    if not os.path.isfile(os.path.join(tpl_build, "effect_template.so")):
        fail("the template build made no effect_template.so")

    inst_lib = root + libdir
    bindir = a.bindir if os.path.isabs(a.bindir) else os.path.join(a.prefix, a.bindir)
    exe = root + os.path.join(bindir, "mpsfsi")
    env["LD_LIBRARY_PATH"] = inst_lib + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    installed_plugins = os.path.join(inst_lib, "mpsfsi", "plugins")
    env["MPSFSI_PLUGIN_PATH"] = tpl_build + ":" + installed_plugins
    p = run([exe, "plugins"], env=env)
    if p.returncode or "template" not in p.stdout:
        fail("`mpsfsi plugins` with MPSFSI_PLUGIN_PATH does not list effect.template")

    # The run finds the template through [plugins] path only.
    env["MPSFSI_PLUGIN_PATH"] = installed_plugins
    scene = os.path.join(tmp, "drag.ini")
    with open(scene, "w") as f:
        f.write(SCENE.format(t_end=T_END, dt=DT, plugin_dir=tpl_build, v0=V0, c=C))
    out = os.path.join(tmp, "out")
    p = run([exe, "run", scene, "--out", out, "--quiet"], env=env, cwd=tmp)
    if p.returncode:
        fail("mpsfsi run exited %d" % p.returncode)
    check_probes(os.path.join(out, "probes.csv"))

    # The plugin's own input check: an unknown role is bad input (exit 2)
    # with a message naming the key and the allowed words.
    with open(scene, "w") as f:
        f.write(SCENE.format(t_end=T_END, dt=DT, plugin_dir=tpl_build, v0=V0, c=C)
                .replace("roles = solid", "roles = soild"))
    p = run([exe, "run", scene, "--out", out + "-bad", "--quiet"], env=env, cwd=tmp)
    if p.returncode != 2 or "unknown role 'soild'" not in p.stdout or "roles" not in p.stdout:
        fail("roles = soild: expected exit 2 naming the role, got %d" % p.returncode)
    shutil.rmtree(tmp, ignore_errors=True)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
