# The free wing's lambda branch (docs/validation.md section 32): the time-marched limit
# cycles (section 24, docs/figures/bifurcation_cfd_cycles.csv) and the harmonic-balance
# cycles of studies/sweep_cycle_branch_hb.toml (docs/figures/cycle_branch_hb.csv).
#   gnuplot docs/scripts/cycle_branch_hb.gp
set terminal pngcairo size 900,560 font "DejaVu Sans,10"
set output "docs/figures/cycle_branch_hb.png"
set termoption noenhanced
set datafile separator ","
set title "Free wing (I 0.02, k 0, alpha 35, 64 x 64): limit-cycle amplitude against bearing damping"
set xlabel "bearing damping lambda"
set ylabel "cycle amplitude (deg)"
set grid
set key bottom left
set xrange [-0.011:0.03]
set key spacing 1.2
set yrange [0:32]
set arrow from 0.0258,0 to 0.0258,32 nohead dt 2 lc rgb "gray40"
set label "CFD onset 0.0258" at 0.0252,14 right tc rgb "gray40"
plot "docs/figures/bifurcation_cfd_cycles.csv" skip 1 using 1:2 with points pt 7 ps 1.8 lc rgb "black" title "time-marched cycles (section 24)", \
     "docs/figures/cycle_branch_hb.csv" skip 1 using (strcol(11) eq "ok" ? $3 : 1/0):2 with linespoints pt 6 ps 1.6 lw 1.5 lc rgb "#d04010" title "harmonic balance (K = 4, held half-wave symmetric, 4 orders), lambda found at each amplitude"
