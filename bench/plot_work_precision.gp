# sens: the work-precision plot of bench/work_precision.cpp: STM error against
# the exact Kepler STM versus CPU time in units of odeint's state-only propagation at 1e-14.
#
#   gnuplot -e "csv='bench/results/work_precision.csv'; png='bench/results/work_precision.png'" \
#     bench/plot_work_precision.gp
#
# The dashed lines are the target: an STM error of 3e-11 within 5.4 odeint state times.
if (!exists("csv")) csv = 'bench/results/work_precision.csv'
if (!exists("png")) png = 'bench/results/work_precision.png'
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
  set terminal pngcairo size 900,640 enhanced font 'Sans,11'
} else {
  set terminal png size 900,640
}
set output png
set datafile separator ','
set logscale xy
set format y '10^{%L}'
set grid xtics ytics mxtics mytics lc rgb '#dddddd'
set key top right box
set xlabel 'CPU time / odeint rkf78 state-only time at rtol = atol = 1e-14'
set ylabel 'STM error vs the exact Kepler STM (max abs / max |Phi|)'
set title 'seed orbit, 17 days: work-precision (labels: rtol = atol)'
set arrow from graph 0, first 3e-11 to graph 1, first 3e-11 nohead dt 2 lc rgb '#888888'
set arrow from first 5.4, graph 0 to first 5.4, graph 1 nohead dt 2 lc rgb '#888888'
sel(m) = sprintf('< grep "^%s," %s', m, csv)
plot sel('sens.variational RK8(7)13M') using 6:5 with linespoints pt 7 title 'sens variational RK8(7)13M', \
     '' using 6:5:(sprintf('%.0e', $2)) with labels offset 1.5,0.6 font ',8' notitle, \
     sel('sens.dual RK8(7)13M') using 6:5 with linespoints pt 5 title 'sens dual RK8(7)13M', \
     sel('sens.variational Verner9(8)') using 6:5 with linespoints pt 6 title 'sens variational Verner 9(8)', \
     '' using 6:5:(sprintf('%.0e', $2)) with labels offset -1.5,-0.6 font ',8' notitle, \
     sel('sens.dual Verner9(8)') using 6:5 with linespoints pt 4 title 'sens dual Verner 9(8)', \
     sel('odeint.rkf78 (hand STM)') using 6:5 with linespoints pt 9 title 'odeint rkf78, hand-written STM'
