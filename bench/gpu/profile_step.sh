#!/usr/bin/env bash
# Where a step's time goes on the GPU machine: `talus bench` with its kernel
# table (--profile-steps: a fence around each kernel, core/kernel_timer.hpp)
# on the standard scenes, then Nsight Compute's counters for a window of
# the 25k column's kernels (time, DRAM and SM throughput, registers,
# occupancy), then the device-memory refusal of `talus run`. Results to $OUT.
#   bash bench/gpu/profile_step.sh [TARBALL [SECONDS]]   (.carry/TARBALL.tar.xz, default head,
#                                                        from bench/gpu/pack.sh build/cuda head)
set -uo pipefail
name=${1:-head}
budget=${2:-300}
root=/tmp/talus-profile
out=${OUT:-$root/out}
mkdir -p "$root" "$out"
tar -C "$root" -xJf ".carry/$name.tar.xz" || { echo "cannot unpack .carry/$name.tar.xz"; exit 1; }
export LD_LIBRARY_PATH=$root/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} OMP_PROC_BIND=false
talus=$root/bin/talus
start=$(date +%s)
left() { echo $((budget - ($(date +%s) - start))); }
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | sed 's/^/card: /' | tee "$out/card.txt"
"$talus" --version | head -1 | tee -a "$out/card.txt"
bench() {  # NAME SCENE [args...]
  local n=$1 scene=$2; shift 2
  echo "== $n ($(left) s left)"
  timeout "$(left)" "$talus" bench "$scene" "$@" --json "$out/$n.json" > "$out/$n.txt" 2> "$out/$n.err"
  echo "rc=$?"; cat "$out/$n.txt"
}
bench sphere_bed_1e6 configs/bench/sphere_bed_1e6.toml --warmup 50 --steps 500 --profile-steps 100
bench column_H10cm configs/bench/column_H10cm.toml --warmup 100 --steps 1000 --profile-steps 200
bench mechsys_equivalent configs/bench/mechsys_equivalent.toml --warmup 200 --steps 2000 --profile-steps 200

# Nsight Compute on 60 kernels of the column's step, well after the set-up.
ncu=$(command -v ncu || ls /opt/nvidia/nsight-compute/*/ncu 2>/dev/null | head -1)
if [ -n "$ncu" ] && [ "$(left)" -gt 90 ]; then
  echo "== ncu ($(left) s left)"
  metrics=gpu__time_duration.sum,dram__bytes.sum,dram__throughput.avg.pct_of_peak_sustained_elapsed
  metrics+=,sm__throughput.avg.pct_of_peak_sustained_elapsed,launch__registers_per_thread,launch__grid_size
  metrics+=,launch__block_size,sm__warps_active.avg.pct_of_peak_sustained_active,smsp__inst_executed.sum
  metrics+=,l1tex__t_sector_hit_rate.pct,lts__t_sector_hit_rate.pct
  timeout $(( $(left) - 30 )) "$ncu" --clock-control none --launch-skip 1500 --launch-count 60 --metrics "$metrics" \
    --csv --page raw "$talus" bench configs/bench/column_H10cm.toml --warmup 150 --steps 20 \
    > "$out/ncu_column.csv" 2> "$out/ncu_column.err"
  echo "ncu rc=$? $(wc -l < "$out/ncu_column.csv") lines"
fi

# A run larger than the card's free memory is refused before anything is
# written (issue: bad input), and one that fits is not.
echo "== memory refusal"
"$talus" run configs/bench/column_H2cm.toml --set simulation.feature_pairs_per_grain=100000 --out "$root/too_big" \
  > "$out/refusal.txt" 2>&1
echo "refused rc=$? directory left: $([ -e "$root/too_big" ] && echo yes || echo no)" | tee -a "$out/refusal.txt"
grep -m1 "device memory" "$out/refusal.txt"
timeout 60 "$talus" run configs/bench/column_H2cm.toml --stop-after 5 --out "$root/fits" > "$out/fits.txt" 2>&1
echo "fits rc=$?" | tee -a "$out/fits.txt"
echo "done with $(left) s left"
