#!/bin/sh
# scan.sh CASE KMAX: img.c's ring table at 10 log-spaced Omega per one-third octave, 18-2239 Hz
case=$1; k=$2
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
/usr/bin/python3 -c "
import numpy as np
for f in np.geomspace(1000*10**(-17/10-0.05), 1000*10**(3/10+0.05), 211): print('%.2f'%f)
" | while read f; do [ -s out/img_sc_${case}_${f}_k${k}_S.txt ] || ./img $case $f $k 240 1 sc_${case}_${f}_k$k scan; done
