#!/usr/bin/env python3
"""Bad [fluid] input must stop the run before it starts with exit 2 and a message
naming the offending section/key (or bodies).

usage: check_bad_input.py MPSFSI CONFIG OUTBASE
"""
import os
import sys

import fluidscene as fs

CASES = [
    # (--set overrides, words the message must contain)
    (["fluid.source=magic"], ["source"]),            # unknown scheme value
    (["fluid.gradient=nabla"], ["gradient"]),
    (["fluid.beta=1.2"], ["beta"]),                  # beta outside (0, 1)
    (["fluid.beta=0"], ["beta"]),
    (["fluid.viscosity=-1e-6"], ["viscosity"]),      # negative viscosity
    (["fluid.re=1.5"], ["re"]),                      # influence radius < 2 d0
    (["body.water.origin=-0.05 0"], ["overlaps"]),   # fluid body overlapping the tank wall
]


def main():
    exe, config, outbase = sys.argv[1:4]
    c = fs.Checker("fluid_bad_input")
    for k, (sets, words) in enumerate(CASES):
        rc, out = fs.run(exe, config, os.path.join(outbase, "case%d" % k),
                         sets + ["simulation.end_time=0.01", "simulation.spacing=0.05"])
        low = out.lower()
        ok = rc == 2 and all(w in low for w in words)
        c.check(ok, "%s: exit %d (want 2), message mentions %s" % (" ".join(sets), rc, words))
        if not ok:
            print(out[-600:])
    c.done()


if __name__ == "__main__":
    sys.exit(main())
