#!/bin/sh
# Integrator comparison on the Gray plate: "what accuracy costs in time".
#
# usage: tests/scene/integrators/compare.sh [BUILD_DIR] [OUT_DIR] [--docs]
#   BUILD_DIR  meson build folder with core/mpsfsi (default /work/build-integ)
#   OUT_DIR    scratch folder for the runs (default /tmp/mpsfsi-compare)
#   --docs     also write docs/validation-integrators.png and the table block
#              of docs/validation-integrators.md
# Scene: tests/scene/integrators/plate.ini (H/d0 = 5, V_f = 0.01), run to END_TIME
# (default 0.15 s, just over half a period), or
# SCENE=path/to.ini in the environment (e.g. configs/oscillating_plate.ini;
# it must have a probe named tip_y recording disp_y at the tip).
# Every run is single-threaded (OMP_NUM_THREADS=1, [simulation] threads = 1);
# cost = user + system CPU seconds of the process (robust on a shared machine),
# wall time is listed too. Reference for the errors: the symplectic (velocity
# Verlet) run, whose sub-step is ~1/30 of the outer step at this resolution, so
# its own period error (w h)^2/24 ~ 1e-8 is negligible: differences to it are
# the time-integration errors of the other runs (the spatial error, common to
# all, is shown separately against the linear theory T = 0.2541 s).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=${1:-/work/build-integ}
out=${2:-/tmp/mpsfsi-compare}
docs=${3:-}
scene=${SCENE:-$here/plate.ini}
exe=$build/core/mpsfsi
end=${END_TIME:-0.15}   # > T/2: the period is twice the first zero crossing of the tip
limit=${RUN_LIMIT:-170} # seconds per run (shared machine); a run over it is listed as FAILED
export OMP_NUM_THREADS=1
mkdir -p "$out"
: > "$out/runs.txt"

run() { # label, then --set arguments
    label=$1; shift
    sets=""
    for s in "$@"; do sets="$sets --set $s"; done
    rm -rf "$out/$label"
    # shellcheck disable=SC2086
    /usr/bin/time -f "%U %S %e" -o "$out/$label.time" timeout "$limit" \
        "$exe" run "$scene" --out "$out/$label" --quiet --set simulation.threads=1 \
        --set simulation.end_time="$end" $sets \
        || { echo "$label FAILED" >&2; return 0; }
    echo "$label $*" >> "$out/runs.txt"
    echo "done: $label ($(cat "$out/$label.time"))"
}

run symplectic solid.integrator.type=symplectic
for dt in 4e-3 2e-3 1e-3 5e-4 2.5e-4; do
    run "newmark_dt$dt" solid.integrator.type=newmark simulation.dt_max=$dt
done
run newmark_full_dt1e-3 solid.integrator.type=newmark solid.integrator.newton=full
for tol in 1e-2 1e-3 1e-4; do
    run "arkode_dirk_klu_rtol$tol" solid.integrator.type=arkode solid.integrator.method=dirk \
        solid.integrator.linear_solver=klu solid.integrator.rtol=$tol
done
run arkode_dirk_spgmr_rtol1e-3 solid.integrator.type=arkode solid.integrator.method=dirk \
    solid.integrator.linear_solver=spgmr solid.integrator.rtol=1e-3
for tol in 1e-3 1e-5; do
    run "arkode_erk_rtol$tol" solid.integrator.type=arkode solid.integrator.method=erk solid.integrator.rtol=$tol
done

python3 "$here/compare.py" "$out" "$root" "$docs"
