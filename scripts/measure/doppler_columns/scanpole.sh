#!/bin/sh
# scanpole.sh: the pole-correction prototype (pole2.py) over the scan's Omega
# where the 15-unit ring misses 1e-3 of |alpha|: 700-1400 Hz on the
# reference track, 18-112 Hz on the damping mat (img.c writes the K files)
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
/usr/bin/python3 -c "
import numpy as np
for f in np.geomspace(1000*10**(-17/10-0.05), 1000*10**(3/10+0.05), 211):
    if 700 <= f <= 1400: print('ref %.2f' % f)
    if f <= 112: print('mat %.2f' % f)
" | while read c f; do ./img $c $f 12 240 1 sp_${c}_${f} konly; done
