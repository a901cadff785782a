#!/usr/bin/env bash
# A long lbdem run over as many SLURM allocations as it needs: each job starts from the newest
# checkpoint in the output folder (or afresh), is told 5 minutes before its time limit (SIGUSR1),
# lets lbdem write a checkpoint and stop (exit code 5), and submits its successor. The chain ends
# when lbdem finishes (exit 0) or fails (any other code: look at the log; nothing is resubmitted).
#
#   sbatch --export=ALL,SCENE=cases/jet_erosion.toml,OUT=runs/jet_full_C2,SETS="--set bonds.strength=2" \
#          cluster/slurm/chain.sbatch
#
# Edit the #SBATCH lines for your cluster (partition, account, modules). Environment: SCENE (required),
# OUT (default runs/<scene stem>), SETS (extra lbdem options), LBDEM (default build/lbdem),
# MPIRUN (default mpirun; srun works too), SBATCH (the submit command, default sbatch).
#SBATCH --job-name=lbdem-chain
#SBATCH --ntasks=16
#SBATCH --time=04:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --output=lbdem-%j.log
set -uo pipefail
cd "${SLURM_SUBMIT_DIR:-$PWD}"
: "${SCENE:?set SCENE to the scene file}"
OUT=${OUT:-runs/$(basename "$SCENE" .toml)}
LBDEM=${LBDEM:-build/lbdem}
MPIRUN=${MPIRUN:-mpirun}
SBATCH=${SBATCH:-sbatch}
NP=${SLURM_NTASKS:-2}
args=("$SCENE" --out "$OUT")
if compgen -G "$OUT/checkpoint_*.h5" > /dev/null; then
  args+=(--restart "$OUT")
  echo "chain: continuing $OUT from its newest checkpoint"
elif [[ -e $OUT ]]; then
  echo "chain: $OUT exists but holds no checkpoint; refusing to overwrite it" >&2
  exit 2
fi
# shellcheck disable=SC2086
$MPIRUN -np "$NP" "$LBDEM" "${args[@]}" ${SETS:-} &
pid=$!
trap 'echo "chain: time is nearly up: asking lbdem to checkpoint and stop"; kill -USR1 $pid' USR1 TERM
rc=0
while kill -0 "$pid" 2> /dev/null; do
  wait "$pid"
  rc=$?
done
case $rc in
  0) echo "chain: $OUT completed" ;;
  5) echo "chain: stopped at a checkpoint; submitting the next job"
     $SBATCH --export=ALL "$0" ;;
  *) echo "chain: lbdem ended with exit code $rc; the chain stops (2 bad input, 3 unstable, 4 output failed)" >&2 ;;
esac
exit "$rc"
