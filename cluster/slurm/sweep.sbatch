#!/usr/bin/env bash
# A sweep as a SLURM job array, one task per value (the values and folders of cluster/sweep.sh):
#
#   sbatch --array=0-5 --export=ALL,SWEEP=bonds,SIZE=full cluster/slurm/sweep.sbatch    # C = 0 ... 2.5 N
#   sbatch --array=0-4 --export=ALL,SWEEP=velocity,SIZE=small cluster/slurm/sweep.sbatch
#
# Each task prepares the bed if it is missing (the first task to need it; others wait for it),
# runs its value and makes its figures. `cluster/sweep.sh bonds full --slurm` submits the same.
#SBATCH --job-name=lbdem-sweep
#SBATCH --ntasks=16
#SBATCH --time=04:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --output=lbdem-sweep-%A_%a.log
set -uo pipefail
cd "${SLURM_SUBMIT_DIR:-$PWD}"
exec cluster/sweep.sh "${SWEEP:-bonds}" "${SIZE:-small}" -np "${SLURM_NTASKS:-2}" --index "${SLURM_ARRAY_TASK_ID:?run as an array job}" ${SEEDS:+--seeds "$SEEDS"}
