# The neutral curves of the roll-damping map (docs/validation.md section 32): the
# shipped march (3 cycles, the first skipped), the march converged over 12 cycles and
# harmonic balance (free K = 1, and the shipped map held half-wave symmetric), from
# docs/figures/neutral_curves_hb.csv
# (docs/scripts/neutral_curves_hb.py).
#   gnuplot docs/scripts/neutral_curves_hb.gp
set terminal pngcairo size 900,560 font "DejaVu Sans,10"
set output "docs/figures/neutral_curves_hb.png"
set termoption noenhanced
set datafile separator ","
set datafile missing ""
set title "Roll-damping map (paper's wing, M 1.4, 64 x 64, 2-deg forced roll): neutral frequency against incidence"
set xlabel "incidence alpha (deg)"
set ylabel "neutral frequency (Cr_thetadot = 0)"
set grid
set key at graph 0.97, graph 0.30 right font ",9"
set xrange [13:42]
set yrange [1.4:3.0]
set label "below the curve the flow feeds the roll" at 16,2.85
plot "docs/figures/neutral_curves_hb.csv" skip 1 using 1:2 with linespoints pt 4 ps 1.6 lw 1.2 lc rgb "gray50" title "march as shipped (3 cycles, skip 1): 198 s", \
     "" skip 1 using 1:3 with linespoints pt 7 ps 1.4 lw 1.5 lc rgb "black" title "march converged (12 cycles, skip 8): 515 s", \
     "" skip 1 using 1:4 with linespoints pt 6 ps 2.0 lw 1.5 lc rgb "#d04010" title "harmonic balance (K = 1 free, Anderson): 160 s", \
     "" skip 1 using 1:5 with linespoints pt 8 ps 1.8 lw 1.5 lc rgb "#1060c0" title "HB held symmetric (K = 1; 3 at 40): 55.7 s (converged march: 387 s), 2026-12-20"
