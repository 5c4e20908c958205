#!/bin/sh
# TYPE_SWAP (core/src/cfg.c): type_swap.sh MPSFSI SCENE.ini
# SCENE.ini is written for the symplectic integrator (a `safety` key in [solid.integrator]).
# With `--set solid.integrator.type=newmark` (and =arkode) it must run: exit 0, and stderr must
# name the key set aside with its line. With the file's own type nothing is set aside.
set -u
MPSFSI=$1
INI=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mpsfsi_swap.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
line=$(grep -n '^safety' "$INI" | cut -d: -f1)
fail=0
for t in newmark arkode; do
    "$MPSFSI" run "$INI" --out "$tmp/$t" --set solid.integrator.type=$t >"$tmp/out" 2>"$tmp/err"
    st=$?
    if [ "$st" -ne 0 ]; then echo "FAIL: type=$t exited $st, expected 0"; cat "$tmp/err"; fail=1; fi
    if ! grep -F -q "ignored: safety (line $line)" "$tmp/err"; then
        echo "FAIL: type=$t: stderr does not name 'safety (line $line)' as ignored"; cat "$tmp/err"; fail=1
    fi
done
"$MPSFSI" run "$INI" --out "$tmp/own" --set solid.integrator.type=symplectic >"$tmp/out" 2>"$tmp/err"
st=$?
if [ "$st" -ne 0 ] || grep -F -q "ignored:" "$tmp/err"; then
    echo "FAIL: type=symplectic (the file's own): exit $st or a key set aside"; cat "$tmp/err"; fail=1
fi
[ "$fail" -eq 0 ] && echo "ok: newmark and arkode run the symplectic scene, safety (line $line) set aside"
exit $fail
