#!/bin/sh
# scripts/run-reference.sh EXE OUTDIR — the analysis of the reference case
# (cases/crts3_geotextile.ini) and its isolating-layer variants: CSVs,
# figures and a one-page summary in OUTDIR.  Called by `make run`.
set -e
exe=${1:-build/slabtrack}
out=${2:-out}
mkdir -p "$out"
ref=cases/crts3_geotextile.ini
echo "slabtrack: reference analysis -> $out/"
# Which step is running, and the time since the start (the moving
# formulation and the coupling map take tens of seconds each).
start=$(date +%s)
step() { echo "slabtrack: [$1/8, $(( $(date +%s) - start )) s] $2"; }

# Receptances: mid-span and above a fastener, symmetric loading.
step 1 "receptances of four track beds"
for c in crts3_geotextile crts3_cushion crts3_damping rigid_support; do
    "$exe" receptance cases/$c.ini --force-at 3.115 --response-at 3.115 \
        -o "$out/receptance_mid_$c.csv"
    "$exe" receptance cases/$c.ini --force-at 2.80 --response-at 2.80 \
        -o "$out/receptance_fastener_$c.csv"
done
"$exe" receptance $ref --force-at 3.115 --plot "$out/receptance_mid.png" \
    -o "$out/receptance_mid.csv"
"$exe" receptance $ref --force-at 2.80 --response-at 2.80 --loading single \
    --response-rail right -o "$out/receptance_cross_rail.csv"

# Wheel-rail force spectra, stationary and moving.
step 2 "wheel-rail force, stationary and moving formulations"
"$exe" force $ref -o "$out/force_stationary.csv" --plot "$out/force_stationary.png" \
    --time-history "$out/force_time_history.csv" --duration 2 --seed 1
"$exe" force $ref --formulation moving -o "$out/force_moving.csv" \
    --plot "$out/force_moving.png"
"$exe" force cases/crts3_damping.ini -o "$out/force_stationary_damping.csv"
# The soft layer at speed: the moving-load Green's function against the
# quasi-stationary receptance (docs/MOVING.md).
"$exe" force cases/crts3_damping.ini --formulation moving \
    -o "$out/force_moving_damping.csv" --plot "$out/force_moving_damping.png"
"$exe" force cases/crts3_damping.ini --formulation moving \
    --set solver.doppler=quasi-static -o "$out/force_moving_damping_qs.csv"
if command -v gnuplot >/dev/null 2>&1; then
    gnuplot <<EOF
set terminal pngcairo size 900,540 font ",11"
set output "$out/doppler_damping.png"
set datafile separator ","
set logscale xy
set xrange [5:300]
set grid
set key top left
set xlabel "frequency (Hz)"
set ylabel "contact-force PSD, wheel 1 (N^2/Hz)"
set title "Damping mat 25 MPa/m, 300 km/h: moving formulation with and without the Doppler effect"
plot "$out/force_moving_damping.csv" using 1:4 with lines lw 2 title "moving-load Green's function", \
     "$out/force_moving_damping_qs.csv" using 1:4 with lines lw 1 dt 2 title "quasi-stationary receptance"
EOF
fi

# Coupled modes of the wheel on the finite track, stiff and soft layer.
step 3 "coupled modes"
"$exe" modes $ref -o "$out/modes_geotextile.csv" --plot "$out/modes_geotextile.png"
"$exe" modes cases/crts3_damping.ini -o "$out/modes_damping.csv" \
    --plot "$out/modes_damping.png"

# Power flow, and the designer's question: geotextile vs damping mat.
step 4 "power flow"
"$exe" power $ref -o "$out/power.csv" --plot "$out/power.png"
"$exe" power $ref --vs cases/crts3_damping.ini -o "$out/power_vs_damping.csv" \
    --plot "$out/power_vs_damping.png"
"$exe" power cases/crts3_damping.ini --formulation moving \
    -o "$out/power_moving_damping.csv" --plot "$out/power_moving_damping.png"

# Screening: the isolating-layer stiffness, coupling map and sweep.
step 5 "coupling map and sweep of the isolating-layer stiffness"
"$exe" coupling-map $ref --param isolating_layer.k --from 10MPa/m \
    --to 1000MPa/m --n 40 --log -o "$out/coupling_map.csv" \
    --plot "$out/coupling_map.png"
"$exe" sweep $ref --param isolating_layer.k --from 10MPa/m --to 1000MPa/m \
    --n 20 --log --points 400 -o "$out/sweep_isolating_layer.csv" \
    --plot "$out/sweep_isolating_layer.png"

# A two-key design study under the moving formulation: isolating-layer
# stiffness x loss factor, 3 x 3 designs on a coarse grid (5-200 Hz every
# 4 Hz) to keep make run fast (docs/STUDY.md).  A journal left by an
# interrupted make run is of this script's own study: start afresh.
rm -f "$out/study_isolating_layer.csv.journal"
"$exe" study $ref --grid isolating_layer.k=10MPa/m:1000MPa/m:3:log \
    --grid isolating_layer.loss_factor=0.05:0.4:3 --formulation moving \
    --fmin 5 --fmax 200 --df 4 --rank p_bed_w --where 'p2_index<0.5' \
    -o "$out/study_isolating_layer.csv" --plot "$out/study_isolating_layer.png" \
    --summary "$out/study_isolating_layer.md" > /dev/null

# Track-bed modes.
step 6 "track-bed modes"
"$exe" slab-modes $ref --free -o "$out/slab_modes_free.csv"
"$exe" slab-modes $ref -o "$out/slab_modes.csv" --plot "$out/slab_modes.png"

# Calibration from the example hammer-test record, and the bed modes with
# and without the wheel-rail system (docs/CALIBRATION.md, docs/MODES.md).
"$exe" slab-modes $ref --at cases/sensors_example.csv \
    -o "$out/slab_modes_at_sensors.csv"
"$exe" calibrate $ref --sensors cases/sensors_example.csv \
    --modes cases/modes_example.csv \
    --fit slab.slab_youngs_modulus,isolating_layer.k \
    -o "$out/calibrated.ini" --plot "$out/calibration.png" > "$out/calibration.csv"
"$exe" modes $ref --bed-shift 300 -o "$out/bed_shift.csv"

# The worked-example figure: one point receptance, four track beds.
step 7 "worked-example figure"
if command -v gnuplot >/dev/null 2>&1; then
gnuplot <<GP
set terminal pngcairo size 1200,750 font 'Helvetica,12'
set output '$out/receptance_isolating_layers.png'
set datafile separator ','
set logscale xy
set grid
set format y '10^{%L}'
set xlabel 'frequency (Hz)'
set ylabel '|{/Symbol a}| (m/N)'
set title 'Rail receptance at mid-span (x = 3.115 m), symmetric loading, CRTS-III plate track bed'
plot '$out/receptance_mid_rigid_support.csv' u 1:4 w l lw 2 dt 2 lc rgb '#444444' t 'rigid base', \
     '$out/receptance_mid_crts3_geotextile.csv' u 1:4 w l lw 2 lc rgb '#1f4e9c' t 'geotextile, k_g = 900 MPa/m', \
     '$out/receptance_mid_crts3_cushion.csv' u 1:4 w l lw 2 lc rgb '#2e8b57' t 'cushion, k_g = 100 MPa/m', \
     '$out/receptance_mid_crts3_damping.csv' u 1:4 w l lw 2 lc rgb '#b03a2e' t 'damping mat, k_g = 25 MPa/m'
GP
fi

# What an accelerometer measures as the train passes: rail and slab
# acceleration levels at a fixed point, geotextile and damping mat
# (docs/RESPONSE.md).
echo "slabtrack: [7/8, $(( $(date +%s) - start )) s] fixed-point response, two track beds"
for c in crts3_geotextile crts3_damping; do
    "$exe" response cases/$c.ini --at rail:3.115 --at slab:3.115,0 \
        --fmin 16 --fmax 1000 -o "$out/response_$c.csv" \
        --bands-out "$out/response_bands_$c.csv"
done
if command -v gnuplot >/dev/null 2>&1; then
gnuplot <<GP
set terminal pngcairo size 1000,560 font 'Helvetica,11'
set output '$out/response_levels.png'
set datafile separator ','
set grid
set key top left
set xtics rotate by -45
set xlabel 'one-third-octave band (Hz)'
set ylabel 'acceleration level (dB re 1e-6 m/s^2)'
set title 'Fixed point x = 3.115 m as the train passes (300 km/h): rail and slab acceleration'
plot '$out/response_bands_crts3_geotextile.csv' u 0:2:xtic(1) w lp lw 2 lc rgb '#1f4e9c' t 'rail, geotextile', \
     '$out/response_bands_crts3_geotextile.csv' u 0:4 w lp lw 2 dt 2 lc rgb '#1f4e9c' t 'slab, geotextile', \
     '$out/response_bands_crts3_damping.csv' u 0:2 w lp lw 2 lc rgb '#b03a2e' t 'rail, damping mat', \
     '$out/response_bands_crts3_damping.csv' u 0:4 w lp lw 2 dt 2 lc rgb '#b03a2e' t 'slab, damping mat'
GP
fi

# One-page summary.
step 8 "summary"
sum="$out/summary.md"
{
    echo "# slabtrack — reference analysis"
    echo
    echo "Case: \`$ref\` (CRTS-III, plate track bed), and the same track with"
    echo "the cushion (100 MPa/m), the damping mat (25 MPa/m) and a rigid base."
    echo "slabtrack $("$exe" --version | cut -d' ' -f2), $(date -u +%Y-%m-%d)."
    echo
    echo "## Rail receptance (symmetric loading)"
    echo
    echo "| case | position | peak | abs(α) at 1 Hz |"
    echo "|---|---|---|---|"
    for c in rigid_support crts3_geotextile crts3_cushion crts3_damping; do
        for p in mid fastener; do
            line=$(grep '^# summary' "$out/receptance_${p}_$c.csv" | sed 's/# summary: //')
            pk=$(echo "$line" | sed 's/;.*//; s/peak |alpha| = //')
            lo=$(echo "$line" | sed 's/.*= //')
            echo "| $c | $p | $pk | $lo |"
        done
    done
    echo
    echo "## Track-bed modes (reference case)"
    echo
    nfree=$(grep -vc '^#\|^mode' "$out/slab_modes_free.csv")
    echo "$nfree free-free modes below slab.f_max; the first on the isolating layer:"
    echo
    echo "| mode | f (Hz) | label |"
    echo "|---|---|---|"
    grep -v '^#\|^mode' "$out/slab_modes.csv" | head -n 12 | \
        awk -F, '{printf "| %s | %.1f | %s |\n", $1, $2, $4}'
    echo
    echo "## Wheel-rail force (reference case, Sato roughness A = 4.15e-8, 300 km/h)"
    echo
    echo "| formulation | wheel 1 RMS force | peak of F/r |"
    echo "|---|---|---|"
    for f in stationary moving; do
        l=$(grep -m 1 '^# summary: wheel 1: rms force' "$out/force_$f.csv" | sed 's/# summary: wheel 1: //')
        echo "| $f | $(echo "$l" | sed 's/ over.*//; s/rms force //') | $(echo "$l" | sed 's/.*peak |F\/r| = //') |"
    done
    for f in stationary_damping:"stationary, damping mat 25 MPa/m" \
             moving_damping:"moving, damping mat 25 MPa/m" \
             moving_damping_qs:"moving, damping mat, quasi-stationary receptance (no Doppler)"; do
        l=$(grep -m 1 '^# summary: wheel 1: rms force' "$out/force_${f%%:*}.csv" | sed 's/# summary: wheel 1: //')
        echo "| ${f#*:} | $(echo "$l" | sed 's/ over.*//; s/rms force //') | $(echo "$l" | sed 's/.*peak |F\/r| = //') |"
    done
    echo
    echo "The moving formulation uses the moving-load Green's function of the periodic"
    echo "track (Doppler shift and the track's memory of a passed load). One-third-octave"
    echo "force levels of wheel 1 on the damping mat, with and without it (dB re 1 N):"
    echo
    echo "| band (Hz) | moving-load Green's function | quasi-stationary |"
    echo "|---|---|---|"
    a=$(grep '^# third-octave force levels, wheel 1' "$out/force_moving_damping.csv" | sed 's/.*): //')
    b=$(grep '^# third-octave force levels, wheel 1' "$out/force_moving_damping_qs.csv" | sed 's/.*): //')
    for band in 20 25 31.5 40 50 63 80 100; do
        la=$(echo "$a" | tr ' ' '\n' | awk -F: -v b=$band '$1 == b {print $2}')
        lb=$(echo "$b" | tr ' ' '\n' | awk -F: -v b=$band '$1 == b {print $2}')
        echo "| $band | $la | $lb |"
    done
    echo
    echo "Parametric excitation of the static load on a smooth rail (moving formulation),"
    echo "wheel 1, line amplitude 2|F_n| (N):"
    echo
    echo "| line (Hz) | amplitude (N) |"
    echo "|---|---|"
    grep '^# parametric: ' "$out/force_moving.csv" | awk '{printf "| %.2f | %.4g |\n", $3, $4}'
    echo
    echo "## Coupled modes (wheel on the finite track): the P2 family"
    echo
    echo "| case | mode | f (Hz) | damping | e_wheel | e_rail | e_bed | label |"
    echo "|---|---|---|---|---|---|---|---|"
    for c in geotextile damping; do
        grep '^[0-9]' "$out/modes_$c.csv" | awk -F, -v c=$c '$7 ~ /^P2/ {printf "| %s | %s | %.2f | %.3f | %.3f | %.3f | %.3f | %s |\n", c, $1, $2, $3, $4, $5, $6, $7}'
    done
    echo
    echo "## Power flow (reference case, per rail side, 1-2000 Hz)"
    echo
    grep '^# total' "$out/power.csv" | sed 's/^# /- /'
    grep '^# bookkeeping' "$out/power.csv" | sed 's/^# /- /'
    echo "- geotextile vs damping mat, stationary formulation: $(grep '^# compare' "$out/power_vs_damping.csv" | head -1 | sed 's/^# compare //')"
    echo "- damping mat 25 MPa/m, moving formulation (moving-load Green's function): $(grep '^# total' "$out/power_moving_damping.csv" | sed 's/^# total //')"
    echo
    echo "## Screening the isolating layer (10-1000 MPa/m)"
    echo
    grep '^# summary' "$out/coupling_map.csv" | sed 's/^# summary: /- /'
    echo
    echo "| k_g (Pa/m) | P2 family (Hz) | RMS force (N) | P_t (W) | P_s (W) | E_TL (dB) |"
    echo "|---|---|---|---|---|---|"
    grep '^[0-9]' "$out/sweep_isolating_layer.csv" | \
        awk -F, '{printf "| %.4g | %s | %.0f | %.1f | %.2f | %.2f |\n", $1, $2, $3, $4, $5, $6}'
    echo
    echo "## Design study: isolating-layer stiffness x loss factor (moving formulation)"
    echo
    best=$(grep -m1 '^| 1 |' "$out/study_isolating_layer.md")
    echo "3 x 3 designs, 5-200 Hz every 4 Hz (a coarse grid, for speed); the"
    echo "lowest track-bed power outside the band to avoid (p2_index < 0.5):"
    echo "design $(echo "$best" | awk -F'|' '{gsub(/ /,""); printf "%s: k_g = %s Pa/m, loss factor %s, P_s = %s W", $3, $4, $5, $6}')."
    grep '^[0-9]* of [0-9]* designs lie' "$out/study_isolating_layer.md" | sed 's/^/Band to avoid: /'
    echo "Map: study_isolating_layer.png; table: study_isolating_layer.md."
    echo
    echo "## What an accelerometer at a fixed point measures (moving formulation)"
    echo
    echo "Rail at x = 3.115 m and slab surface below it, the whole train passing"
    echo "(roughness + parametric excitation), one-third-octave acceleration levels,"
    echo "dB re 1e-6 m/s² (response_levels.png; docs/RESPONSE.md):"
    echo
    echo "| band (Hz) | rail, geotextile | slab, geotextile | rail, damping mat | slab, damping mat |"
    echo "|---|---|---|---|---|"
    for c in crts3_geotextile crts3_damping; do
        grep '^[0-9]' "$out/response_bands_$c.csv" | cut -d, -f1,2,4 > "$out/.levels_$c"
    done
    # the same bands in both files (the same --fmin/--fmax)
    paste -d, "$out/.levels_crts3_geotextile" "$out/.levels_crts3_damping" | \
        awk -F, '$1 == $4 && ($1 == 31.5 || $1 == 63 || $1 == 125 || $1 == 250 || $1 == 630) {printf "| %s | %.1f | %.1f | %.1f | %.1f |\n", $1, $2, $3, $5, $6}'
    rm -f "$out/.levels_crts3_geotextile" "$out/.levels_crts3_damping"
    echo
    echo "Figures: receptance_isolating_layers.png, receptance_mid.png, slab_modes.png,"
    echo "force_stationary.png, force_moving.png, force_moving_damping.png, doppler_damping.png, modes_geotextile.png, modes_damping.png,"
    echo "power.png, power_vs_damping.png, power_moving_damping.png, coupling_map.png, sweep_isolating_layer.png,"
    echo "study_isolating_layer.png, response_levels.png."
} > "$sum"
echo "slabtrack: wrote $(ls "$out" | wc -l) files in $(( $(date +%s) - start )) s; summary in $sum"
