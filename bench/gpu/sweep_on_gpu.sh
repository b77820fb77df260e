#!/usr/bin/env bash
# A sweep on the GPU machine, one call at a time: the sweep directory goes
# back and forth between calls as .carry/NAME.tar.xz, so that each call goes
# on where the last one stopped (talus sweep run skips done runs and resumes
# stopped ones from their checkpoints).
#   bash bench/gpu/sweep_on_gpu.sh SWEEP_FILE NAME [SECONDS [JOBS]]
# Binaries: .carry/sweep_talus.tar.xz (bench/gpu/pack.sh build/cuda sweep_talus talus).
# The first call plans the sweep there (the cost model's prediction is then
# the card's); later calls unpack .carry/NAME.tar.xz (the NAME.tar.xz this
# script returned, moved to .carry/). JOBS (default 1) runs share the card
# at once: without MPS the card time-slices between processes, and three
# small columns stepped 4x slower in all than one alone (bench/README.md,
# "Several runs on one card"). After SECONDS (default 540; leave about 2
# minutes of the call for planning a new sweep and 1 for packing) the
# sweep is sent SIGINT: each running run ends with a checkpoint.
# Returned to $OUT: NAME.tar.xz (the directory without the frames of runs
# already analysed; a file over 15 MB comes in parts NAME.tar.xz.00, .01:
# `cat` them), sweep.log, status.txt, card.txt, and the report's two tables when a run is done
# (its fss.json is in the directory). At most 8 files come back: keep a sweep under 45 MB.
set -uo pipefail
sweep=${1:?sweep file}
name=${2:?name of the sweep directory}
budget=${3:-540}
jobs=${4:-1}
root=/tmp/talus-sweep
out=${OUT:-$root/out}
mkdir -p "$root" "$out"
tar -C "$root" -xJf .carry/sweep_talus.tar.xz || { echo "cannot unpack .carry/sweep_talus.tar.xz"; exit 1; }
export LD_LIBRARY_PATH=$root/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} OMP_PROC_BIND=false
talus=$root/bin/talus
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | sed 's/^/card: /' | tee "$out/card.txt"
"$talus" --version | head -1 | tee -a "$out/card.txt"
git log -1 --format='tree commit %H' 2>/dev/null | tee -a "$out/card.txt"
dir=$root/$name
[ -f ".carry/$name.tar.xz" ] && tar -C "$root" -xJf ".carry/$name.tar.xz"
# The sweep file's scene paths are relative to it: run it from the tree.
timeout -s INT -k 60 "$budget" "$talus" sweep run "$sweep" --out "$dir" --jobs "$jobs" > "$out/sweep.log" 2>&1
echo "sweep run exit $?"; tail -n 15 "$out/sweep.log"
"$talus" sweep status "$dir" | tee "$out/status.txt"
grep -q " done " "$out/status.txt" && "$talus" report "$dir" --no-figures > "$root/report.log" 2>&1 &&
  cp "$dir/report/runout_directions.csv" "$dir/report/runout_classes.csv" "$out/"
# The frames of an analysed run stay here; a stopped run keeps them (its resume continues run.h5).
excludes=()
while IFS=$'\t' read -r id _ state _; do
  [ "$state" = done ] && excludes+=(--exclude="$name/runs/$id/run.h5" --exclude="$name/runs/$id/run.xdmf")
done < <(tail -n +2 "$dir/manifest.tsv")
tar -C "$root" "${excludes[@]}" -cJf "$out/$name.tar.xz" "$name"
if [ "$(stat -c %s "$out/$name.tar.xz")" -gt 15000000 ]; then
  split -b 15000000 -d "$out/$name.tar.xz" "$out/$name.tar.xz." && rm "$out/$name.tar.xz"
fi
ls -la "$out"
