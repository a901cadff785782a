#!/usr/bin/env bash
# The one-factor-at-a-time study of the cohesionless bed (issue 19, docs/results.md "Why C = 0
# erodes less than the seed's"): each row is one factor at one value, C = 0, u_j = 1.5 m/s, on
# three beds (seeds 1-3) of the small scene (3 s) or one bed of the full scene (5 s):
#   cluster/study_c0.sh list                 the rows and their commands
#   cluster/study_c0.sh ROW [small|full]     run one row (default small), e.g. viscous10
#   cluster/study_c0.sh all [small|full]     every row in turn
#   any further option goes to sweep.sh and lbdem (e.g. --set run.end_time=1.6)
# Runs go to runs/sweep_bonds_<size>_study_<ROW>_seeds3/bonds.strength=0/seed<S>/ (full:
# runs/sweep_bonds_full_study_<ROW>/bonds.strength=0/), figures by io/plot.py; the table:
#   python3 io/sweep_table.py runs/sweep_bonds_small_study_*_seeds3/bonds.strength=0/seed* \
#     --mean --pool --times 0.5,1,2,3
# Cost: a small row is 3 runs of 60-120 s at -np 2 on an idle 2-core machine (c20: twice that);
# a full row is one run of about 27 min.
set -euo pipefail
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
declare -A rows=(
  [baseline]=""
  [refill_equilibrium]="--set 'coupling.refill=\"equilibrium\"'"
  [viscous10]="--set 'contact.tangential=\"viscous\"' --set contact.gamma_s=10.0"
  [friction05]="--set contact.friction=0.5"
  [rh07]="--set coupling.hydraulic_radius=0.7"
  [rh09]="--set coupling.hydraulic_radius=0.9"
  [ramp002]="--set boundary.top.1.ramp_time=0.02"
  [ramp005]="--set boundary.top.1.ramp_time=0.05"
  [c20]="--set fluid.lattice_speed=20.0"
  [viscous10_norolling]="--set 'contact.tangential=\"viscous\"' --set contact.gamma_s=10.0 --set contact.rolling_friction=0.0"
  [dx032]="--set domain.dx=3.2e-4"
  [dx025]="--set domain.dx=2.5e-4"
  [dx015]="--set domain.dx=1.5e-4"
  [h50]="@h50"
  [h90]="@h90"
)
# ramp002, ramp005: the jet's start, 0.02 and 0.05 s against the scene's 0.2 s (the lattice fluid's
# sound speed is c/sqrt(3) = 5.8 m/s; the box's acoustic time is about 0.03 s, the scene's comment
# says: 0.05 s is the sharpest start that stays longer than it)
# dx032, dx025: the lattice spacing (the small scene's 0.4 mm gives D/dx = 6-9; 0.32 and 0.25 mm
# divide its box and give 7.5-11 and 9.6-14.4; 0.32 mm cost 2.8 times the baseline's runs, 0.25 mm
# about 4-6 times); dx015 is for the full scene: 0.15 mm against its 0.23 mm gives D/dx = 16-24
# (mean 20) against 10.4-15.6, 1754 x 1000 cells: the first second of jet took 1058 s at -np 2
# (--set run.end_time=1.0), the 5 s would take about 1.5 h
# the nozzle-to-bed distance H: the domain (and the top wall under the nozzle) 20 mm lower or
# higher; the bed, its surface and the jet stay as they are
declare -A heights=([small,h50]="0.090 0.084" [small,h90]="0.130 0.124" [full,h50]="0.130 0.124"
  [full,h90]="0.170 0.164")
order=(baseline refill_equilibrium viscous10 friction05 rh07 rh09 ramp002 ramp005 c20 viscous10_norolling h50 h90 dx032
  dx025 dx015)
what=${1:?usage: cluster/study_c0.sh list | ROW [small|full] | all [small|full]}
size=${2:-small}
shift $(( $# < 2 ? $# : 2 ))
extra=("$@")
# a row's options for this size (the @ rows: the domain height and top wall of the table above)
row_options() {
  if [[ ${rows[$1]} == @* ]]; then
    local hw=(${heights[$size,$1]})
    echo "--set domain.height=${hw[0]} --set particles.top_wall=${hw[1]}"
  else
    echo "${rows[$1]}"
  fi
}
if [[ $what == list ]]; then
  seeds_opt=" --seeds 3"
  [[ $size == full ]] && seeds_opt=""
  for r in "${order[@]}"; do
    echo "$r: cluster/sweep.sh bonds $size --values 0$seeds_opt --tag study_$r $(row_options "$r")"
  done
  exit 0
fi
run_row() {
  local r=$1 seeds=(--seeds 3)
  [[ -v rows[$r] ]] || { echo "study_c0.sh: unknown row '$r' (cluster/study_c0.sh list)" >&2; exit 2; }
  [[ $size == full ]] && seeds=()
  eval "set -- $(row_options "$r")"
  "$script_dir/sweep.sh" bonds "$size" --values 0 "${seeds[@]+"${seeds[@]}"}" --tag "study_$r" "$@" \
    "${extra[@]+"${extra[@]}"}"
}
if [[ $what == all ]]; then
  for r in "${order[@]}"; do run_row "$r"; done
else
  run_row "$what"
fi
