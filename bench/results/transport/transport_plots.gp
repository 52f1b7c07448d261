set terminal pngcairo size 800,500 noenhanced font ',10'
set key outside right
set xlabel 'blur operators'
set xtics 1
set grid
set style data linespoints
set output 'fig5_2_linear_fps.png'
set title 'Exp. 1: frame rate at receiver (producer 50 fps)'
set ylabel 'frames per second'
set yrange [0:55]
plot for [i=2:*] 'linear_fps.dat' using 1:i title columnheader(i)
set output 'fig5_3_linear_drops.png'
set title 'Exp. 1: frames dropped in the pipeline'
set ylabel 'dropped frames (% of produced)'
set yrange [0:*]
plot for [i=2:*] 'linear_drops.dat' using 1:i title columnheader(i)
set output 'fig5_4_linear_latency.png'
set title 'Exp. 1: latency of received frames (p50)'
set ylabel 'latency (ms)'
set logscale y
set yrange [*:*]
plot for [i=2:*] 'linear_latency.dat' using 1:i title columnheader(i)
unset logscale y
set output 'fig5_6_parallel_drops.png'
set title 'Exp. 2: frames dropped per receiver (parallel pipelines)'
set xlabel 'parallel pipelines (one blur each)'
set ylabel 'dropped frames (% of produced)'
set yrange [0:*]
plot for [i=2:*] 'parallel_drops.dat' using 1:i title columnheader(i)
set output 'fig5_7_parallel_latency.png'
set title 'Exp. 2: latency of received frames (p50)'
set ylabel 'latency (ms)'
set logscale y
set yrange [*:*]
plot for [i=2:*] 'parallel_latency.dat' using 1:i title columnheader(i)
unset logscale y
set output 'fig5_8_sync_latency.png'
set title 'Exp. 3: synchronous single frame: pipeline vs stand-alone (p50)'
set xlabel 'blur operators'
set ylabel 'latency (ms)'
set yrange [0:*]
plot for [i=2:*] 'sync_latency.dat' using 1:i title columnheader(i)
