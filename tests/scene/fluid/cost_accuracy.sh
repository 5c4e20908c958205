#!/bin/bash
# Accuracy against cost for fluid.mps (docs/validation-fluid.md, "What accuracy costs").
# usage: [MODE=quick] [PLOT_ONLY=1] [IMG=DIR] tests/scene/fluid/cost_accuracy.sh [BUILD_DIR] [OUT_DIR]
#   IMG  where the PNGs go (default: docs/img)
#   BUILD_DIR  meson build folder (default: build)   OUT_DIR  data (default: BUILD_DIR/cost-accuracy)
# Runs, one at a time on one thread, each under /usr/bin/time (CPU time is the measure that
# survives a shared machine; wall time is recorded too):
#   * Martin & Moyce dam break (configs/dam_break.ini, to T = 6.3) at d0 = a/10, a/20, a/40
#     for the scheme sets below, and a/80 for default and standard; a finer run is skipped for a scheme whose a/20 run predicts more
#     than ~4 min of CPU (each halving of d0 costs ~8x: 4x the particles, 2x the steps);
#   * Lobovsky dam break (configs/dam_break_lobovsky.ini, to 0.36 s) at 10 mm and 5 mm,
#     default and standard scheme, and the default at the paper's Courant 0.2 (the config sets 0.4).
# MODE=quick: a/10 and a/20 and Lobovsky 10 mm only. Not a meson test (minutes, not seconds).
# INSTR=1: also count the instructions of the a/10 dam-break runs with valgrind (callgrind),
# a load-independent cost; PLOT_ONLY=1 INSTR=1 does only that and the plots.
# Then cost_accuracy.py computes the errors exactly as check_dam_break.py / check_lobovsky.py
# (it imports their functions) and cost_accuracy.gp plots docs/img/fluid_cost_accuracy.png and
# docs/img/wedge_cost_accuracy.png (the wedge numbers come from wedge_cost_accuracy.dat).
set -u
root=$(cd "$(dirname "$0")/../../.." && pwd)
build=${1:-$root/build}; out=${2:-$build/cost-accuracy}
exe=$build/core/mpsfsi; here=$root/tests/scene/fluid; img=${IMG:-$root/docs/img}
mode=${MODE:-full}
mkdir -p "$out" "$img"
export OMP_NUM_THREADS=1

# scheme name | --set options (keys of docs/config.md, fluid.mps)
schemes='default|
standard|fluid.source=standard fluid.laplacian=standard fluid.gradient=standard fluid.ecs=false fluid.ds=false fluid.clamp_negative=true fluid.collision=true
hs_ds|fluid.ecs=false fluid.laplacian=standard fluid.gradient=standard
cholmod|fluid.ppe_solver=cholmod
courant0.1|fluid.courant=0.1
courant0.4|fluid.courant=0.4'

# run_case DIR CONFIG SET...: one simulation; DIR.time gets "wall user sys", DIR.rc the exit status.
run_case() {
  local dir=$1 cfg=$2; shift 2
  local args=()
  for s in "$@"; do args+=(--set "$s"); done
  rm -rf "$dir"
  /usr/bin/time -f "%e %U %S" -o "$dir.time" "$exe" run "$cfg" --out "$dir" \
      --set simulation.threads=1 "${args[@]}" > "$dir.log" 2>&1
  echo $? > "$dir.rc"
  echo "$(basename "$dir"): exit $(cat "$dir.rc"), wall user sys = $(tail -1 "$dir.time")"
}

# cpu_of DIR: user + sys seconds of a finished case (0 if missing).
cpu_of() { [ -f "$1.time" ] && tail -1 "$1.time" | awk '{print $2 + $3}' || echo 0; }

dam_break() {
  local name=$1 res=$2 sets=$3
  local d0; d0=$(awk -v n="$res" 'BEGIN{printf "%.6g", 0.1 / n}')
  # shellcheck disable=SC2086
  run_case "$out/db_${name}_a$res" "$root/configs/dam_break.ini" \
      simulation.spacing="$d0" simulation.end_time=0.4598 $sets
}

lobovsky() {
  local name=$1 mm=$2 sets=$3
  # shellcheck disable=SC2086
  run_case "$out/lob_${name}_${mm}mm" "$root/configs/dam_break_lobovsky.ini" \
      simulation.spacing="$(awk -v m="$mm" 'BEGIN{print m / 1000}')" simulation.end_time=0.36 $sets
}

# Dam break at a/TO unless 8x the CPU time of the a/FROM run (halving d0: 4x the particles,
# 2x the steps) exceeds ~4 min; a missing a/FROM run counts as unaffordable.
refine_if_affordable() {
  local name=$1 from=$2 to=$3 sets=$4 predicted
  predicted=$(awk -v c="$(cpu_of "$out/db_${name}_a${from}")" 'BEGIN{print (c > 0 ? 8 * c : 1e9)}')
  if awk -v p="$predicted" 'BEGIN{exit !(p > 240)}'; then
    echo "db_${name}_a${to}: skipped (predicted $predicted s CPU > 240 s)"
    rm -f "$out/db_${name}_a${to}".{rc,time,log}
  else
    dam_break "$name" "$to" "$sets"
  fi
}

if [ -z "${PLOT_ONLY:-}" ]; then
  echo "start $(date -u +%H:%M) UTC, load: $(cut -d' ' -f1-3 /proc/loadavg)" | tee "$out/load.txt"
  while IFS='|' read -r name sets; do
    for res in 10 20; do dam_break "$name" "$res" "$sets"; done
  done <<< "$schemes"
  # The Lobovsky config sets Courant 0.4; courant0.2 is the paper's step on that scene.
  for name in default standard courant0.2; do
    sets=$(grep "^$name|" <<< "$schemes
courant0.2|fluid.courant=0.2" | cut -d'|' -f2)
    lobovsky "$name" 10 "$sets"
    [ "$mode" = quick ] || lobovsky "$name" 5 "$sets"
  done
  if [ "$mode" != quick ]; then
    while IFS='|' read -r name sets; do refine_if_affordable "$name" 20 40 "$sets"; done <<< "$schemes"
    # a/80 for the two ends of the scheme range, under the same ~4 min CPU limit.
    for name in default standard; do
      refine_if_affordable "$name" 40 80 "$(grep "^$name|" <<< "$schemes" | cut -d'|' -f2)"
    done
  fi
  echo "end $(date -u +%H:%M) UTC, load: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/load.txt"
fi
  if [ -n "${INSTR:-}" ]; then
    # Instruction counts (valgrind callgrind, user space, load-independent) of the a/10 runs:
    # ~50x slower than native, so only the coarsest resolution.
    while IFS='|' read -r name sets; do
      args=()
      for s in simulation.threads=1 simulation.spacing=0.01 simulation.end_time=0.4598 $sets; do
        args+=(--set "$s")
      done
      rm -rf "$out/ir_${name}_a10"
      valgrind --tool=callgrind --callgrind-out-file=/dev/null "$exe" run "$root/configs/dam_break.ini" \
          --out "$out/ir_${name}_a10" "${args[@]}" 2>&1 >/dev/null | sed -n 's/.*Collected : //p' \
          > "$out/db_${name}_a10.ir"
      echo "db_${name}_a10: $(cat "$out/db_${name}_a10.ir") instructions"
    done <<< "$schemes"
  fi
python3 "$here/cost_accuracy.py" "$out" | tee "$out/table.md"
gnuplot -e "out='$out'; img='$img'; here='$here'" "$here/cost_accuracy.gp"
echo "plots in $img"
