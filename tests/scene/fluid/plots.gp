# gnuplot -e "out='DIR'; img='docs/img'" tests/scene/fluid/plots.gp
set terminal pngcairo size 900,600 font ",11"
ref = '/work/shared/refdata/dam_break/'
d = out.'/plot/'

set output img.'/fluid_dam_break_front.png'
set title 'Dam break, n^2 = 2: surge front vs Martin and Moyce (1952)'
set xlabel 'T = t (2g/a)^{1/2}'; set ylabel 'Z = x_{front} / a'; set key left top; set grid
plot [0:8][1:10] ref.'pysph_martin_moyce_1952_n2_2_a2.25in_front.dat' w p pt 7 ps 1.3 t 'Martin-Moyce a = 2.25 in', \
     ref.'pysph_martin_moyce_1952_n2_2_a1.125in_front.dat' w p pt 5 ps 1.2 t 'Martin-Moyce a = 1.125 in', \
     for [n in "10 20 40 80"] d.'db_front_a'.n.'.dat' w l lw 2 t 'MPS d0 = a/'.n

set output img.'/fluid_lobovsky_front.png'
set title 'Lobovsky dam break (H = 0.3 m, d0 = 5 mm): surge front'
set xlabel 't [s]'; set ylabel 'x_{front} [m]'
$codes << EOD
0.10 0.71
0.20 0.94
0.30 1.22
0.35 1.37
EOD
plot [0:0.45][0.5:1.65] $codes w p pt 7 ps 1.5 t 'five established codes (+-1.5 %)', \
     d.'lob_front.dat' w l lw 2 t 'fluid.mps, Courant 0.4 (the config)', \
     d.'lob_front_courant0.2.dat' w l lw 2 dt 2 t 'fluid.mps, Courant 0.2 (the paper)'

set output img.'/fluid_lobovsky_pressure.png'
set title 'Lobovsky dam break: pressure on the right wall'
set xlabel 't [s]'; set ylabel 'p [Pa]'; set key right top
plot [0.3:1.0] d.'lob_p.dat' u 1:2 w l t '3 mm', '' u 1:3 w l t '15 mm', '' u 1:4 w l t '30 mm', '' u 1:5 w l t '80 mm'

set output img.'/fluid_hydrostatic_pressure.png'
set title 'Hydrostatic tank: probe pressures'
set xlabel 't [s]'; set ylabel 'p [Pa]'; set key outside
plot d.'hs_p.dat' u 1:2 w l t 'y = 0.05', '' u 1:3 w l t 'y = 0.15', '' u 1:4 w l t 'y = 0.25', '' u 1:5 w l t 'y = 0.35'
