# gnuplot -e "out='DIR'; img='docs/img'; here='tests/scene/fluid'" tests/scene/fluid/cost_accuracy.gp
# (cost_accuracy.sh calls it): error against CPU time, log-x, points labelled by resolution.
set logscale x; set grid

set output img.'/fluid_cost_accuracy.png'
set terminal pngcairo size 1500,650 font ",11"
db = out.'/dam_break.dat'
stats db u 6 nooutput
nblocks = STATS_blocks - 1  # stats counts the empty block after the last double blank line
set multiplot layout 1,2 title "Dam break (Martin and Moyce 1952, n^2 = 2): front error against CPU time, one thread; labels d0 = a/N"
set key inside right bottom font ',10'
set title "RMS of (Z - Z_{exp})/Z_{exp} at the 8 data points 1 <= T <= 6.3 (check\\_dam\\_break.py)"
set xlabel 'CPU time, user + sys [s] (log)'; set ylabel 'RMS deviation from the experiment [%]'
plot for [k=0:nblocks-1] db index k u 6:(100*$4) w lp lw 2 pt 7 ps 1.2 t columnheader(1), \
     for [k=0:nblocks-1] db index k u 6:(100*$4):(sprintf('a/%d', $2)) w labels offset 0,0.9 font ',9' notitle
set logscale y; set key inside right top
set title "RMS difference from the finest default run (a/80; a/20 with MODE=quick) at the same T"
set ylabel 'RMS deviation from the finest default run [%] (log)'
plot for [k=0:nblocks-1] db index k u 6:(100*$11) w lp lw 2 pt 7 ps 1.2 t columnheader(1), \
     for [k=0:nblocks-1] db index k u 6:(100*$11):(sprintf('a/%d', $2)) w labels offset 0,0.9 font ',9' notitle
unset multiplot
unset logscale y; set logscale x
set terminal pngcairo size 1000,650 font ",11"
set key outside right top

set output img.'/wedge_cost_accuracy.png'
set title "Elastic wedge at 30 m/s: error against CPU time\n(numbers of docs/validation-wedge.md, not re-run; labels: delta/d0 of the solid)"
set ylabel '|error| [%]'
w = here.'/wedge_cost_accuracy.dat'
plot w index 0 u 8:(abs($5)) w lp lw 2 pt 7 ps 1.3 lc rgb '#2060c0' t 'd_C(2.2 ms) vs 11.1 mm, one resolution', \
     w index 0 u 8:(abs($7)) w lp lw 2 pt 5 ps 1.3 lc rgb '#c03020' t 'keel plateau p_A vs 8.0 MPa, one resolution', \
     w index 1 u 8:(abs($5)) w p pt 6 ps 1.6 lw 2 lc rgb '#2060c0' t 'd_C, water under the keel 2x finer', \
     w index 1 u 8:(abs($7)) w p pt 4 ps 1.6 lw 2 lc rgb '#c03020' t 'p_A, water under the keel 2x finer', \
     w index 0 u 8:(abs($5)):(sprintf('%d', $1)) w labels offset 0,1 font ',9' notitle, \
     w index 0 u 8:(abs($7)):(sprintf('%d', $1)) w labels offset 0,-1 font ',9' notitle, \
     w index 1 u 8:(abs($5)):(sprintf('%dr', $1)) w labels offset 1.5,0.6 font ',9' notitle, \
     w index 1 u 8:(abs($7)):(sprintf('%dr', $1)) w labels offset 1.5,-0.6 font ',9' notitle, \
     w u 8:($10 != 0 ? abs($5) : 1/0) w p pt 6 ps 3 lc rgb 'red' t 'run failed (exit 1)'
