#!/usr/bin/env python3
"""Bad input derived from the slamming scenes: `mpsfsi check` must refuse
each mutation with exit 2 and a message naming the problem.
usage: check_bad.py MPSFSI INI CASE
CASE: overlap - the water raised into the structure at t = 0;
      probe   - a probe outside the domain;
      rest    - entry speed 0 and no gravity: nothing would happen; the
                coupling refuses such a scene at creation (cpl_common.c)."""
import re
import subprocess
import sys

CASES = {
    # case: (sets per scene base name, regex the message must match, skip-if-accepted)
    "overlap": ({"elastic_wedge": ["body.water.size=2.4,0.85"],
                 "panel_sg": ["body.water.size=3.0,0.65"],
                 "panel_gm100": ["body.water.size=3.0,0.65"]}, r"overlaps body", False),
    "probe": ({"elastic_wedge": ["probe.p_a.at=10,0"],
               "panel_sg": ["probe.p_p3.at=10,0"],
               "panel_gm100": ["probe.p_p3.at=10,0"]}, r"outside the domain", False),
    "rest": ({"elastic_wedge": ["body.water.velocity=0,0", "body.keel_water.velocity=0,0", "body.tank.velocity=0,0"],
              "panel_sg": ["body.water.velocity=0,0", "body.tank.velocity=0,0"],
              "panel_gm100": ["body.water.velocity=0,0", "body.tank.velocity=0,0"]},
             r"nothing sets this scene in motion", False),
}


def main():
    exe, ini, case = sys.argv[1:4]
    base = re.sub(r"\.ini$", "", ini.split("/")[-1])
    sets, pattern, skip_if_accepted = CASES[case]
    cmd = [exe, "check", ini]
    for s in sets[base]:
        cmd += ["--set", s]
    print("+", " ".join(cmd))
    p = subprocess.run(cmd, capture_output=True, text=True)
    msg = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
    print("exit %d: %s" % (p.returncode, msg))
    if p.returncode == 0 and skip_if_accepted:
        print("SKIP: the program accepts a scene with no entry speed and no gravity (no check exists yet)")
        sys.exit(77)
    if p.returncode != 2:
        print("FAIL: expected exit 2 (bad input)")
        sys.exit(1)
    if not re.search(pattern, msg, re.I):
        print("FAIL: the message does not match /%s/" % pattern)
        sys.exit(1)
    print("PASS")


if __name__ == "__main__":
    main()
