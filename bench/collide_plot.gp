# collide.png from collide.dat (tangible-bench collide): for each method, its slide-fast rows
# (the hardest sliding) paced at 1 kHz against the mesh size, p50 solid and p99.9 dashed.
# tangible-bench runs it as: gnuplot -e "dat='OUT/collide.dat'; out='OUT/collide.png'" collide_plot.gp
# collide.dat's columns: method faces pacing trajectory p50_ns p99_ns p999_ns max_ns pop_throughs.
if (!exists("dat") || !exists("out")) {
  print "collide_plot.gp: give the data and the image: gnuplot -e \"dat='collide.dat'; out='collide.png'\" collide_plot.gp"
  exit status 2
}
set terminal pngcairo size 1000,640
set output out
set logscale xy
set xlabel 'triangles'
set ylabel 'ns per tick, slide-fast at 2.5 mm/tick, paced at 1 kHz'
set key outside right
set grid
set title 'Collision query per tick, paced at 1 kHz with memory traffic: p50 (solid), p99.9 (dashed)'
methods = "hybrid brute-force embree grid-scan"
rows(m) = sprintf("< awk '$1==\"%s\" && $3==\"paced\" && $4==\"slide-fast\"' '%s'", m, dat)
# Two curves per method, p50 then p99.9: j = 2 * (method - 1) + (0: p50, 1: p99.9).
method(j) = word(methods, j / 2 + 1)
plot for [j=0:2*words(methods)-1] rows(method(j)) using 2:(column(j % 2 == 0 ? 5 : 7)) \
     with linespoints lw 2 - j % 2 dt 1 + j % 2 lc j / 2 + 1 title (method(j) . (j % 2 == 0 ? ' p50' : ' p99.9'))
