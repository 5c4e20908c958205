#!/bin/bash
# Full-resolution validation of fluid.mps (docs/validation-fluid.md).
# usage: tests/scene/fluid/validate.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR  meson build folder (default: build)     OUT_DIR  data (default: BUILD_DIR/validation-fluid)
# Runs: hydrostatic tank at d0 = 0.01 m; Martin & Moyce dam break at a/20, a/40, a/80;
# Lobovsky dam break at 5 mm (the config's Courant 0.4 and the paper's 0.2); the scheme-noise table at d0 = 0.025 m. Then plots
# PNGs into docs/img/ with gnuplot. Expect about an hour on a 2-core machine.
# PLOT_ONLY=1 re-plots existing data.
set -eu
root=$(cd "$(dirname "$0")/../../.." && pwd)
build=${1:-$root/build}; out=${2:-$build/validation-fluid}
exe=$build/core/mpsfsi; here=$root/tests/scene/fluid; img=$root/docs/img
mkdir -p "$out" "$img"
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
if [ -z "${PLOT_ONLY:-}" ]; then
  python3 "$here/check_hydrostatic.py" "$exe" "$root/configs/hydrostatic.ini" "$out/hydrostatic" \
      --set simulation.spacing=0.01 | tee "$out/hydrostatic.txt" || true
  python3 "$here/check_dam_break.py" "$exe" "$root/configs/dam_break.ini" "$out/dam_break" \
      --spacings 0.005 0.0025 0.00125 | tee "$out/dam_break.txt" || true
  python3 "$here/check_lobovsky.py" "$exe" "$root/configs/dam_break_lobovsky.ini" "$out/lobovsky" \
      --tol 0.03 | tee "$out/lobovsky.txt" || true
  # The same at the paper's Courant 0.2 (the config sets 0.4: docs/validation-fluid.md, section 3).
  python3 "$here/check_lobovsky.py" "$exe" "$root/configs/dam_break_lobovsky.ini" "$out/lobovsky_courant0.2" \
      --tol 0.03 --set fluid.courant=0.2 | tee "$out/lobovsky_courant0.2.txt" || true
  "$here/scheme_noise.sh" "$exe" "$out/noise" 0.025 4.0 || true
fi
python3 "$here/plot_data.py" "$out"
gnuplot -e "out='$out'; img='$img'" "$here/plots.gp"
echo "plots in $img"
