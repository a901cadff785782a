#!/usr/bin/env bash
# One lbdem run in one SLURM allocation. Five minutes before the time limit SLURM sends SIGUSR1;
# lbdem then writes a checkpoint and stops (exit code 5): continue it with cluster/slurm/chain.sbatch
# (same SCENE and OUT) or by hand with `--restart OUT`.
#
#   sbatch --export=ALL,SCENE=cases/jet_erosion.toml,OUT=runs/jet_full cluster/slurm/run.sbatch
#SBATCH --job-name=lbdem
#SBATCH --ntasks=16
#SBATCH --time=04:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --output=lbdem-%j.log
set -uo pipefail
cd "${SLURM_SUBMIT_DIR:-$PWD}"
: "${SCENE:?set SCENE to the scene file}"
OUT=${OUT:-runs/$(basename "$SCENE" .toml)}
# shellcheck disable=SC2086
${MPIRUN:-mpirun} -np "${SLURM_NTASKS:-2}" "${LBDEM:-build/lbdem}" "$SCENE" --out "$OUT" ${SETS:-} &
pid=$!
trap 'kill -USR1 $pid' USR1 TERM
rc=0
while kill -0 "$pid" 2> /dev/null; do
  wait "$pid"
  rc=$?
done
exit "$rc"
