#!/bin/sh
# Full-resolution validation of the slamming scenes (docs/validation-wedge.md,
# docs/validation-panels.md): runs, time histories against the reference
# files, PNG snapshots of fluid pressure / solid sigma_xx like the paper's
# Figs. 3, 8 and 10, and summary.json with the wall time of every run.
#
# usage: tests/scene/wedge/validate.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR  default /work/build-wedge   (needs core/mpsfsi and the plugins)
#   OUT_DIR    default /tmp/wedge-validation (runs, tables, summary.json)
# environment:
#   MODE=full   (default) the configs as they are: wedge delta/d0 = 3, 4, 5 to
#               2.4 ms; SG at 4 m/s (delta/d0 = 3, 4) to 25 ms and 3 m/s
#               (delta/d0 = 3); GM100 (delta/d0 = 3, 4) to 70 ms. The panel
#               runs take hours on 2 cores.
#   MODE=quick  what fits a shared 2-core machine (every run < ~3 min): the
#               wedge runs are the full ones; the panels stop early in smaller
#               tanks (SG 4 m/s to 6 ms in 0.6 x 0.2 m, GM100 to 30 ms in
#               1.0 x 0.25 m; snapshots at 2, 4, 6 ms and 10, 20, 30 ms instead
#               of the paper's 6-24 ms and 35, 65 ms) - the numbers in the docs
#               say which mode made them.
#               The quick tanks are narrower than the 1.0 m wedge and BLOCK
#               the flow (docs/validation-panels.md, "Tank blockage"): their
#               loads are a confined flow's; the full mode uses the configs'
#               3.0 m x 0.6 m tank.
#   THREADS=N   [simulation] threads (default 1; results do not depend on it).
#   PNG_DIR     where the figures go (default docs/img of the source tree).
#   PLOT_ONLY=1 skip the runs, redo summary.json and the figures from OUT.
#   SCENES=wedge  only the wedge runs and the wedge figures (default: wedge panels).
# Both couplings run at one resolution of each scene (the default integrator,
# symplectic, everywhere); pressure_gradient runs every resolution.
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
SRC=$(cd "$HERE/../../.." && pwd)
BUILD=${1:-/work/build-wedge}
OUT=${2:-/tmp/wedge-validation}
MODE=${MODE:-full}
SCENES=${SCENES:-wedge panels}
has_scene() { case " $SCENES " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
THREADS=${THREADS:-1}
PNG_DIR=${PNG_DIR:-$SRC/docs/img}
EXE=$BUILD/core/mpsfsi
REF=/work/shared/refdata/elastic_wedge/fsietvf_zhang_2021_high_speed_water_entry_of_an_elastic_wedge_
mkdir -p "$OUT" "$PNG_DIR"
RUNS=""

run() { # label ini sets...
    label=$1; ini=$2; shift 2
    if [ "${PLOT_ONLY:-0}" = 1 ]; then RUNS="$RUNS $label:$OUT/$label"; return 0; fi
    echo "== $label: $EXE run $ini $*"
    set -- "$ini" --out "$OUT/$label" --quiet --set simulation.threads="$THREADS" "$@"
    if "$EXE" run "$@" > "$OUT/$label.log" 2>&1; then echo "   ok"; else echo "   FAILED (exit $?), see $OUT/$label.log"; fi
    python3 "$HERE/post.py" series "$OUT/$label" "$OUT/$label.dat" || true
    RUNS="$RUNS $label:$OUT/$label"
}

# ---- elastic wedge (paper 3.1) ------------------------------------------
W=$SRC/configs/elastic_wedge.ini
run wedge_pg_3 "$W" --set simulation.spacing=0.013333333
run wedge_pg_4 "$W" --set simulation.spacing=0.01
run wedge_pg_5 "$W" --set simulation.spacing=0.008
run wedge_pi_4 "$W" --set simulation.spacing=0.01 --set coupling.type=pressure_integration
# the fluid under the keel twice as fine ([body.keel_water] refine = 2): with the
# paper's finest solid (delta/d0 = 5) and with a solid at delta/d0 = 10, at the
# paper's Courant 0.2: at the config's 0.1 the first stops at 1.80 ms (step collapse;
# docs/validation-wedge.md, "Time step of the impact")
run wedge_pg_5_keel2 "$W" --set simulation.spacing=0.008 --set body.keel_water.refine=2 --set fluid.courant=0.2
run wedge_pg_10_keel2 "$W" --set simulation.spacing=0.008 --set body.keel_water.refine=2 --set body.wedge.spacing=0.004 --set fluid.courant=0.2

if has_scene panels; then
# ---- marine panels (paper 3.2) -------------------------------------------
SG=$SRC/configs/panel_sg.ini
GM=$SRC/configs/panel_gm100.ini
if [ "$MODE" = quick ]; then
    SGT="--set simulation.end_time=6e-3 --set body.water.origin=-0.3,-0.2 --set body.water.size=0.6,0.2"
    SGT="$SGT --set body.tank.origin=-0.3,-0.2 --set body.tank.size=0.6,0.2"
    GMT="--set simulation.end_time=30e-3 --set body.water.origin=-0.5,-0.25 --set body.water.size=1.0,0.25"
    GMT="$GMT --set body.tank.origin=-0.5,-0.25 --set body.tank.size=1.0,0.25"
else
    SGT=""; GMT=""
fi
# shellcheck disable=SC2086
run sg4_pg_3 "$SG" $SGT
# shellcheck disable=SC2086
# delta/d0 = 4: the keel flange's row one step lower (configs/panel_sg.ini, A9)
run sg4_pg_4 "$SG" $SGT --set simulation.spacing=0.002375 --set body.flange.points=0.0055,0.0022,0.075,0.0022
# shellcheck disable=SC2086
run sg4_pi_3 "$SG" $SGT --set coupling.type=pressure_integration
if [ "$MODE" != quick ]; then
    run sg3_pg_3 "$SG" --set body.water.velocity=0,3 --set body.tank.velocity=0,3
fi
# shellcheck disable=SC2086
run gm_pg_3 "$GM" $GMT
# shellcheck disable=SC2086
run gm_pg_4 "$GM" $GMT --set simulation.spacing=0.0035
# shellcheck disable=SC2086
run gm_pi_3 "$GM" $GMT --set coupling.type=pressure_integration
fi

# ---- numbers ----------------------------------------------------------------
# shellcheck disable=SC2086
python3 "$HERE/post.py" summary "$OUT/summary.json" $RUNS > /dev/null
echo "summary: $OUT/summary.json"

# ---- figures ----------------------------------------------------------------
for f in y_displacement_analytical y_displacement_fourey_2010_sph_fem y_displacement_li_2015_sph_fem \
         pressure_point_A_analytical pressure_point_A_oger_2010_sph pressure_point_A_khayyer_2018_sph; do
    [ -f "$REF$f.csv" ] && tr ',' ' ' < "$REF$f.csv" > "$OUT/ref_$f.dat"
done
gnuplot <<EOF
set terminal pngcairo size 900,600 font ",11" noenhanced
set grid
set key top left
set output "$PNG_DIR/wedge_dC_convergence.png"
set title "Elastic wedge, 30 m/s: deflection at C (x = 0.30 m), inwards"
set xlabel "t [ms]"; set ylabel "d_C [mm]"; set xrange [0:2.4]
plot "$OUT/ref_y_displacement_analytical.dat" u (\$1*1e3):(\$2*1e3) w l lw 3 lc rgb "black" t "Scolan 2004 (semi-analytical)", \
     "$OUT/ref_y_displacement_fourey_2010_sph_fem.dat" u (\$1*1e3):(\$2*1e3) w l dt 2 lc rgb "gray40" t "Fourey 2010 SPH-FEM", \
     "$OUT/ref_y_displacement_li_2015_sph_fem.dat" u (\$1*1e3):(\$2*1e3) w l dt 3 lc rgb "gray40" t "Li 2015 SPH-FEM", \
     "$OUT/wedge_pg_3.dat" u 1:"d_c" w l lw 2 t "mpsfsi delta/d0 = 3", \
     "$OUT/wedge_pg_4.dat" u 1:"d_c" w l lw 2 t "mpsfsi delta/d0 = 4", \
     "$OUT/wedge_pg_5.dat" u 1:"d_c" w l lw 2 t "mpsfsi delta/d0 = 5", \
     "$OUT/wedge_pi_4.dat" u 1:"d_c" w l dt 4 lw 2 t "mpsfsi delta/d0 = 4, pressure_integration", \
     "$OUT/wedge_pg_5_keel2.dat" u 1:"d_c" w l dt 5 lw 2 t "mpsfsi delta/d0 = 5, fluid under the keel 2x finer"
set output "$PNG_DIR/wedge_pA.png"
set title "Elastic wedge, 30 m/s: keel pressure p_A (delta/d0 = 5)"
# the first one or two steps of the contact reach 30-100 MPa (p ~ rho V d0 / dt): off the scale
set ylabel "p [MPa]"; set key top right; set yrange [-10:40]
plot "$OUT/wedge_pg_5.dat" u 1:"p_a" w l lc rgb "#2060c0" t "mpsfsi pressure_gradient", \
     "$OUT/wedge_pg_5_keel2.dat" u 1:"p_a" w l lc rgb "#d07020" t "mpsfsi, fluid under the keel 2x finer", \
     "$OUT/ref_pressure_point_A_analytical.dat" u (\$1*1e3):(\$2*10) w l lw 3 lc rgb "black" t "Scolan 2004", \
     "$OUT/ref_pressure_point_A_oger_2010_sph.dat" u (\$1*1e3):(\$2*10) w l dt 2 lc rgb "gray40" t "Oger 2010 SPH", \
     "$OUT/ref_pressure_point_A_khayyer_2018_sph.dat" u (\$1*1e3):(\$2*10) w l dt 3 lc rgb "gray40" t "Khayyer 2018 SPH"
set output "$PNG_DIR/wedge_pABCD.png"
set autoscale y
set title "Elastic wedge, 30 m/s: pressure at A-D (delta/d0 = 5)"
plot for [c in "p_a p_b p_c p_d"] "$OUT/wedge_pg_5.dat" u 1:(column(c)) w l lw 2 t c
EOF

panel_plot() { # name title runs...
    name=$1; title=$2; shift 2
    cmds=""; for r in "$@"; do cmds="$cmds \"$OUT/$r.dat\" u 1:\"d_d3\" w l lw 2 t \"$r D3\", \"$OUT/$r.dat\" u 1:\"d_d5\" w l dt 2 lw 2 t \"$r D5\","; done
    pcmds=""; for c in p_p1 p_p2 p_p3 p_p4 p_p5; do pcmds="$pcmds \"$OUT/$1.dat\" u 1:\"$c\" w l lw 2 t \"$c\","; done
    gnuplot <<EOF
set terminal pngcairo size 900,600 font ",11" noenhanced
set grid; set key top left
set output "$PNG_DIR/${name}_deflection.png"
set title "$title: deflection at D3 and D5 (inwards)"
set xlabel "t [ms]"; set ylabel "d [mm]"
plot ${cmds%,}
set output "$PNG_DIR/${name}_pressure.png"
set title "$title: pressure at P1-P5 ($1)"
set ylabel "p [MPa]"
plot ${pcmds%,}
EOF
}
if has_scene panels; then
    panel_plot panel_sg "SG panel, 4 m/s" sg4_pg_3 sg4_pg_4 sg4_pi_3
    panel_plot panel_gm100 "GM100 panel, 1 m/s" gm_pg_3 gm_pg_4 gm_pi_3
fi

. "$HERE/snapshot.sh"
for t in 1.0 1.5 1.9 2.4; do snapshot wedge_pg_5 $t "wedge_snap_${t}ms.png" -0.75 0.75 -0.12 0.3 "Elastic wedge 30 m/s, delta/d0 = 5"; done
for t in 0.3 1.5; do snapshot wedge_pg_5_keel2 $t "wedge_keel2_snap_${t}ms.png" -0.45 0.45 -0.15 0.12 "Elastic wedge 30 m/s, delta/d0 = 5, fluid under the keel 2x finer"; done
if has_scene panels; then
    if [ "$MODE" = quick ]; then SGS="2 4 6"; GMS="10 20 30"; else SGS="6 12 18 24"; GMS="35 65"; fi
    for t in $SGS; do snapshot sg4_pg_3 $t "panel_sg_snap_${t}ms.png" -0.55 0.6 -0.1 0.2 "SG panel 4 m/s, delta/d0 = 3"; done
    for t in $GMS; do snapshot gm_pg_3 $t "panel_gm100_snap_${t}ms.png" -0.55 0.6 -0.1 0.2 "GM100 panel 1 m/s, delta/d0 = 3"; done
fi
echo "figures in $PNG_DIR"
