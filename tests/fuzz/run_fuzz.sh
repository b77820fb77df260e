#!/usr/bin/env bash
# The readers, fuzzed: libFuzzer (Debian's clang) with AddressSanitizer and
# UndefinedBehaviorSanitizer on the scene parser, the checkpoint reader and
# the triangle mesh reader, each for SECONDS (default 20), from the corpus
# kept in tests/fuzz/corpus/. A crash leaves its input in WORK/crash-* and
# fails; turn it into a test (tests/io/scene_parser_test.cpp,
# tests/io/checkpoint_test.cpp, tests/io/triangle_mesh_file_test.cpp) and add
# it to the corpus.
#   tests/fuzz/run_fuzz.sh [SECONDS [WORK_DIR]]
set -euo pipefail
seconds=${1:-20}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
work=${2:-$(mktemp -d /tmp/talus_fuzz.XXXXXX)}
mkdir -p "$work"
clang=$(command -v clang++ || command -v clang++-14 || true)
[ -n "$clang" ] || { echo "run_fuzz: clang++ not found (Debian: apt-get install clang)"; exit 1; }
# NDEBUG as in the Release build: toml++ asserts on some bad input in debug builds only.
flags=(-std=c++17 -O1 -g -DNDEBUG -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I"$repo")
build() {  # NAME SOURCES...
  local name=$1; shift
  "$clang" "${flags[@]}" "$@" -o "$work/$name" 2> "$work/$name.build.log" || { cat "$work/$name.build.log"; exit 1; }
}
cd "$repo"
# toml++ header-only here, so that it is instrumented and fuzzed with the parser.
build scene_parser_fuzz -DTOML_HEADER_ONLY=1 tests/fuzz/scene_parser_fuzz.cpp io/scene.cpp io/scene_schema.cpp \
  io/scene_parser.cpp io/toml_text.cpp io/scene_writer.cpp io/content_hash.cpp io/triangle_mesh_file.cpp &
build checkpoint_fuzz tests/fuzz/checkpoint_fuzz.cpp io/checkpoint.cpp io/content_hash.cpp io/atomic_file.cpp &
build triangle_mesh_fuzz tests/fuzz/triangle_mesh_fuzz.cpp io/triangle_mesh_file.cpp &
wait
status=0
for target in scene_parser checkpoint triangle_mesh; do
  # The corpus grows in WORK; the repository's corpus is only read.
  mkdir -p "$work/corpus_$target"
  if ! (cd "$work" && "./${target}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
          -print_final_stats=1 "corpus_$target" "$here/corpus/$target" > "$target.log" 2>&1); then
    echo "run_fuzz: $target: FAILED"; tail -n 40 "$work/$target.log"; status=1
    continue
  fi
  echo "run_fuzz: $target: $(grep -E '^stat::number_of_executed_units' "$work/$target.log" | awk '{print $2}') inputs in ${seconds} s, no failure"
done
[ "$status" -eq 0 ] && [ -z "${2:-}" ] && rm -rf "$work"
exit "$status"
