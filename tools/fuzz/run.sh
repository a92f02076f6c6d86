#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for a bounded time, seeded from files in the
# tree. Usage: tools/fuzz/run.sh [SECONDS_PER_TARGET (default 30)] [TARGET...]
# Builds the `fuzz` preset first (clang-14 with libclang-rt-14-dev, see tools/deps.sh).
# A crash leaves its input as build/fuzz/crashes/TARGET/crash-*; add it to the seed list of
# tests/fuzz as a regression input.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
secs=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(y4m raw_yuyv timestamps config calib_file calib_points detect)
build=$root/build/fuzz
cmake --preset fuzz >/dev/null
cmake --build "$build" -j2 --target "${targets[@]/#/fuzz_}" >/dev/null

# Seeds: files of the tree that each reader accepts, plus small generated takes' files.
seeds() {
  case $1 in
    y4m|raw_yuyv|detect) find "$root/tests" "$root/tools" -name '*.y4m' -size -2M 2>/dev/null | head -20
                         printf 'YUV4MPEG2 W4 H2 F30:1 Ip A1:1 C422\nFRAME\n%s' '0123456789abcdef' >"$2/tiny.y4m" ;;
    timestamps) find "$root/tests" "$root/tools" -name '*.ts' -size -1M 2>/dev/null | head -20
                printf '0\n33333\n66667\n' >"$2/three.ts" ;;
    config) find "$root" -path "$root/build" -prune -o -name 'mocapi.conf' -print -o -name '*.conf' -print | head -20 ;;
    calib_file) find "$root" -path "$root/build" -prune -o -name 'calib*.txt' -print | head -20 ;;
    calib_points) find "$root" -path "$root/build" -prune -o -name 'calib_points*.csv' -print | head -20
                  printf 'x,y,z,left_u,left_v,right_u,right_v\n0,0,0,1,2,3,4\n' >"$2/one.csv" ;;
  esac
}

status=0
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t
  crashes=$build/crashes/$t
  mkdir -p "$corpus" "$crashes"
  seeds "$t" "$corpus" | while read -r f; do cp -n "$f" "$corpus/" 2>/dev/null || true; done
  start=$(date +%s)
  if ! "$build/tests/fuzz/fuzz_$t" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=1024 \
       -artifact_prefix="$crashes/" -print_final_stats=0 "$corpus" >"$build/fuzz_$t.log" 2>&1; then
    echo "fuzz_$t: FAILED (see $build/fuzz_$t.log, inputs in $crashes)"
    status=1
  else
    echo "fuzz_$t: ok, $(( $(date +%s) - start )) s, corpus $(ls "$corpus" | wc -l) inputs"
  fi
done
exit $status
