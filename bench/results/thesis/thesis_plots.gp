set terminal pngcairo size 1200,420 noenhanced font ',9'
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set grid ytics
set key top right
do for [fig in "10_1 10_2 10_3 10_5"] {
  set output 'fig'.fig.'.png'
  set multiplot layout 1,3 title (fig eq "10_1" ? "Figure 10.1: Sifter fps (from Sifter CPU time), database at 4 m" : \
      fig eq "10_2" ? "Figure 10.2: Sifter fps (from Sifter CPU time), database at 2 m" : \
      fig eq "10_3" ? "Figure 10.3: quality (% descriptors right and under cutoff 100), database at 4 m" : \
      "Figure 10.5: quality (% descriptors right and under cutoff 100), database at 2 m")
  do for [q in "2 3 4"] {
    set title 'query at '.q.' m'
    set ylabel (fig eq "10_1" || fig eq "10_2") ? 'frames per second' : '% of query descriptors'
    set yrange [0:*]
    plot 'fig'.fig.'_q'.q.'.dat' using 2:xtic(1) title 'original', '' using 3 title 'segmented', '' using 4 title 'rescaled'
  }
  unset multiplot
}
set terminal pngcairo size 900,420 noenhanced font ',9'
set output 'fig_oxford.png'
set style data linespoints
set title 'Oxford zoom sequences: quality at cutoff 100 (db = img1, mo database)'
set xlabel 'image (zoom grows 2..6)'
set ylabel '% of query descriptors'
plot 'oxford.dat' using 1:2 title 'boat mo original', '' using 1:3 title 'boat so original', '' using 1:4 title 'boat so rescaled', \
     '' using 1:5 title 'bark mo original', '' using 1:6 title 'bark so original', '' using 1:7 title 'bark so rescaled'
