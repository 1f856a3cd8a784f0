# The DTDoA pipeline's speed as a figure: fixes per second of each path of uwb_dtdoa_rate, in
# 3-D and with a known height (2-D), against the issue's 10^6 fixes/s per core. Every bar is
# one core's rate except "records, 2 engines on 2 threads", which is the 2-core machine's.
#
#   build/bench/uwb_dtdoa_rate --csv /tmp/dtdoa_3d.csv
#   build/bench/uwb_dtdoa_rate --height --csv /tmp/dtdoa_2d.csv
#   gnuplot -e "in3='/tmp/dtdoa_3d.csv'; in2='/tmp/dtdoa_2d.csv'; out='docs/img/dtdoa_rate.png'; \
#               title_extra='200 tags, best of 8 rounds, 2026-12-22, 031181f'" bench/dtdoa_rate.gp
if (!exists("in3")) in3 = 'dtdoa_3d.csv'
if (!exists("in2")) in2 = 'dtdoa_2d.csv'
if (!exists("out")) out = 'dtdoa_rate.png'
if (!exists("title_extra")) title_extra = ''
set terminal pngcairo size 1100,520 font ',11'
set output out
set datafile separator ','
set title sprintf("DTDoA tag pipeline, thesis lab (uwb\\_dtdoa\\_rate) %s", title_extra)
set style data histogram
set style histogram clustered gap 1
set style fill solid 0.85 border -1
set boxwidth 0.9
set ylabel 'fixes per second [millions]'
set yrange [0:2.2]
set ytics 0.1
set grid ytics lc rgb '#dddddd'
set xtics rotate by -20 left scale 0
set key top center horizontal opaque
set arrow from graph 0, first 1.0 to graph 1, first 1.0 nohead lw 2 dt 2 lc rgb '#d62728' front
set label 'issue target: 10^6 per core' at graph 0.01, first 1.03 tc rgb '#d62728' front
set bmargin 7
set rmargin 8
plot in3 every ::1 using ($4/1e6):xtic(1) title '3-D' lc rgb '#1f77b4', \
     in2 every ::1 using ($4/1e6) title 'known height (2-D)' lc rgb '#ff7f0e'
