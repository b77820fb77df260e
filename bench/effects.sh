#!/usr/bin/env bash
# What each physics effect of the step costs: one scene benched with every
# effect the scene file allows switching off, each in turn, side by side in
# one call (the same machine and load), with the step variant talus chose.
#   bench/effects.sh [SCENE] [talus bench options...]   (default configs/bench/mechsys_equivalent.toml)
#   TALUS=build/cuda/app/talus bench/effects.sh ...
# Effects off: friction (mu = 0 for every material: no tangential spring, no
# history), damping (damping_ratio = 0: no dashpot), walls (the base removed:
# the grains fall freely and touch only each other), energy bookkeeping
# (simulation.energy_bookkeeping = false: no dissipation records).
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
talus=${TALUS:-$top/build/openmp/app/talus}
scene=${1:-$top/configs/bench/mechsys_equivalent.toml}
shift || true
extra=("$@")
[ ${#extra[@]} -gt 0 ] || extra=(--warmup 50 --steps 500 --profile-steps 0)
materials=$(grep -A1 '^\[\[materials\]\]' "$scene" | sed -n 's/^name *= *"\(.*\)"/\1/p')
off_friction=(); off_damping=()
for m in $materials; do
  off_friction+=(--set "materials.$m.friction=0")
  off_damping+=(--set "materials.$m.restitution=" --set "materials.$m.damping_ratio=0")
done
off_walls=(--set "walls=")
off_energy=(--set "simulation.energy_bookkeeping=false")
printf '%-13s %-44s %10s %10s %10s\n' effects variant ms/step ps/s "vs all on"
base=""
for case in all friction damping walls energy; do
  case $case in
    all) sets=() ;;
    friction) sets=("${off_friction[@]}") ;;
    damping) sets=("${off_damping[@]}") ;;
    walls) sets=("${off_walls[@]}") ;;
    energy) sets=("${off_energy[@]}") ;;
  esac
  json=$(mktemp)
  if ! "$talus" bench "$scene" "${sets[@]}" "${extra[@]}" --json "$json" > /dev/null 2> "$json.err"; then
    echo "$case off: talus bench failed: $(tail -n 2 "$json.err")"; rm -f "$json" "$json.err"; continue
  fi
  read -r variant ms rate < <(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d["physics"], d["seconds_per_step"]*1e3, d["particle_steps_per_second"])' "$json")
  [ -z "$base" ] && base=$ms
  label=$([ "$case" = all ] && echo "all on" || echo "$case off")
  printf '%-13s %-44s %10.4f %10.4g %9.1f%%\n' "$label" "$variant" "$ms" "$rate" "$(python3 -c "print(100*($ms/$base-1))")"
  rm -f "$json" "$json.err"
done
