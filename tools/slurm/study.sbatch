#!/bin/bash
# An example Slurm job: a qsphere study (reproduce with many realisations per N) over several
# nodes, one MPI rank per node using all of its cores. Rank 0 runs the study's plan and every
# rank starts the steps it is given (optimisations, impact ensembles, profiles…) with its
# threads; the study directory must be on a file system all nodes share. Submit with
#   sbatch tools/slurm/study.sbatch
# and again after a time limit: steps whose outputs are complete are skipped (OUT/.steps/), on
# any number of nodes. Edit the #SBATCH lines for your cluster and the command at the bottom.
#SBATCH --job-name=qsphere-study
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=04:00:00
#SBATCH --output=qsphere-study-%j.log
set -euo pipefail

QSPHERE="${QSPHERE:-$HOME/qsphere/build/tools/qsphere}"  # built with libopenmpi-dev present
OUT="${OUT:-$SLURM_SUBMIT_DIR/study-R100}"                 # on the shared file system
THREADS="${SLURM_CPUS_PER_TASK:-0}"                        # per rank (0: the node's cores)

# One rank per node, not bound to a core: each rank's steps use the node's cores (--jobs steps
# at once per rank, default one per thread). With a Slurm built with PMIx, the srun line does the
# same: srun --mpi=pmix --cpu-bind=none --kill-on-bad-exit=1 "$QSPHERE" … (without --mpi=pmix or
# pmi2, every task would run the whole study on its own; without --kill-on-bad-exit a rank that
# dies may leave the others waiting until the time limit).
mpirun --map-by ppr:1:node --bind-to none \
  "$QSPHERE" --threads "$THREADS" reproduce \
    --realisations 100 --impacts 10000 --optimize-evals 3000 --seed 1 \
    -o "$OUT"
