#!/bin/sh
# docs/study.slurm — a slabtrack design study on a Slurm cluster
# (docs/STUDY.md): 4 nodes x 8 ranks, 2 OpenMP threads per rank.
#   sbatch docs/study.slurm
# Resubmitting the same script after a time-out or a node failure goes on
# from the journal (--resume): only the missing designs are computed.
#SBATCH --job-name=slabtrack-study
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=8
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=study-%j.log
set -e
export OMP_NUM_THREADS=$SLURM_CPUS_PER_TASK
export OMP_PROC_BIND=close OMP_PLACES=cores
# the journal and the CSV live on a file system rank 0 writes to
out=$HOME/studies/layer_study.csv
mkdir -p "$(dirname "$out")"
resume=""
[ -f "$out.journal" ] && resume=--resume
srun --cpu-bind=cores build/slabtrack-mpi study cases/crts3_damping.ini \
    --formulation moving \
    --sample 4096 --method sobol --seed 11 \
    --range isolating_layer.k=10MPa/m:1000MPa/m:log \
    --range isolating_layer.loss_factor=0.05:0.4 \
    --range fastener.stiffness=20MN/m:60MN/m \
    --threads "$OMP_NUM_THREADS" $resume \
    --rank p_bed_w --where 'p2_index<0.5' --where 'tl_db>=8' \
    --pareto p_bed_w,force_rms_n --summary "${out%.csv}.md" \
    -o "$out"
