#!/usr/bin/env bash
# A sweep of the jet erosion test over one scene key, every run on the same prepared bed:
#   cluster/sweep.sh bonds                 C in {0, 0.5, 1, 1.5, 2, 2.5} N at u_j = 1.5 m/s
#   cluster/sweep.sh velocity              u_j in {0.4, 0.5, 0.6, 0.7, 0.8} m/s at C = 0 (onset)
# Options: small|full (default small), -np N (default 2), --slurm (submit a SLURM job array, one
# task per value, instead of running here), --index K (run value K only: what each array task does),
# --seeds N (repeat every value on N realisations of the bed: seeds 1..N, seed 1 being the standard
# bed; --seed-from S skips the first S-1), --tag T (a variant of the scene: runs go to
# runs/sweep_<name>_<size>_T...), --values "V1 V2 ..." (other values of the key), any further option
# goes to lbdem (e.g. --set run.end_time=1).
# Runs go to runs/sweep_<name>_<size>/<key>=<value>/ (with --seeds N:
# runs/sweep_<name>_<size>_seedsN/<key>=<value>/seedS/); then
# io/plot.py makes the sweep figures in runs/sweep_<name>_<size>/.
set -euo pipefail
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$script_dir/.." && pwd)
name=${1:?usage: cluster/sweep.sh bonds|velocity [small|full] [-np N] [--slurm] [--index K] [lbdem options]}
shift
size=small; np=2; slurm=0; index=-1; seeds=0; seed_from=1; tag=; user_values=; args=()
while [[ $# -gt 0 ]]; do
  case $1 in
    small|full) size=$1 ;;
    -np) np=$2; shift ;;
    --slurm) slurm=1 ;;
    --index) index=$2; shift ;;
    --seeds) seeds=$2; shift ;;
    --seed-from) seed_from=$2; shift ;;
    --tag) tag=$2; shift ;;
    --values) user_values=$2; shift ;;
    *) args+=("$1") ;;
  esac
  shift
done
case $name in
  bonds) key=bonds.strength; values=(0 0.5 1 1.5 2 2.5); extra=() ;;
  velocity) key=jet; values=(0.4 0.5 0.6 0.7 0.8); extra=(--set bonds.strength=0) ;;
  *) echo "sweep.sh: unknown sweep '$name' (bonds or velocity)" >&2; exit 2 ;;
esac
[[ -n $user_values ]] && read -r -a values <<< "$user_values"
top=runs/sweep_${name}_$size
[[ -n $tag ]] && top=${top}_$tag
[[ $seeds -gt 0 ]] && top=${top}_seeds$seeds
cd "$repo"
if [[ $slurm == 1 ]]; then
  "$script_dir/jet.sh" "$size" -np "$np" --bed-only
  mkdir -p "$top"
  sbatch --array=0-$((${#values[@]} - 1)) --ntasks="$np" --job-name="lbdem-$name" --output="$top/slurm-%a.out" \
    --wrap "cd '$repo' && '$script_dir/sweep.sh' $name $size -np $np --seeds $seeds --seed-from $seed_from ${tag:+--tag $tag} ${user_values:+--values '$user_values'} --index \$SLURM_ARRAY_TASK_ID $(printf '%q ' "${args[@]+"${args[@]}"}")"
  exit 0
fi
for k in "${!values[@]}"; do
  [[ $index -ge 0 && $index != "$k" ]] && continue
  v=${values[k]}
  if [[ $key == jet ]]; then
    set_args=(--set "boundary.top.1.velocity=[0.0, -$v]")  # the nozzle segment of [[boundary.top]]
  else
    set_args=(--set "$key=$v")
  fi
  if [[ $seeds -gt 0 ]]; then
    for ((sd = seed_from; sd <= seeds; ++sd)); do
      out=$top/$key=$v/seed$sd
      bed_opt=()
      [[ $sd -gt 1 ]] && bed_opt=(--bed-seed "$((2024 + sd))")
      echo "=== $name sweep: $key = $v, bed $sd -> $out"
      "$script_dir/jet.sh" "$size" -np "$np" "${bed_opt[@]+"${bed_opt[@]}"}" "${extra[@]+"${extra[@]}"}" \
        "${set_args[@]}" --out "$out" --quiet "${args[@]+"${args[@]}"}"
    done
    continue
  fi
  out=$top/$key=$v
  echo "=== $name sweep: $key = $v -> $out"
  "$script_dir/jet.sh" "$size" -np "$np" "${extra[@]+"${extra[@]}"}" "${set_args[@]}" --out "$out" --quiet \
    "${args[@]+"${args[@]}"}"
done
if [[ $index -lt 0 ]]; then
  if [[ $seeds -gt 0 ]]; then
    /usr/bin/python3 "$repo/io/plot.py" --sweep "$top" "$top"/*=*/seed*/
  else
    /usr/bin/python3 "$repo/io/plot.py" --sweep "$top" "$top"/*=*/
  fi
fi
exit 0
