#!/usr/bin/env bash
# Runs every libFuzzer target (tests/fuzz, and the wire decoder's tests/wire/fuzz_packet.cpp)
# for a bounded time, seeded from files in the tree, MOCAPI_FUZZ_JOBS targets at a time
# (default: the number of cores). Usage: tools/fuzz/run.sh [--build] [SECONDS_PER_TARGET (default 30)] [TARGET...]
# Builds the `fuzz` preset first (clang-14 with libclang-rt-14-dev, see tools/deps.sh); --build
# only builds. Each target starts from tests/fuzz/inputs/TARGET (committed seeds and past crash
# inputs) plus files of the tree. A crash, leak, timeout or out-of-memory input is kept as
# build/fuzz/crashes/TARGET/* and copied to tests/fuzz/inputs/TARGET/, where the target's
# regression test (ctest fuzz_regress_TARGET, every build) runs it: commit it with the fix.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build_only=0
if [ "${1:-}" = --build ]; then build_only=1; shift; fi
secs=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(y4m raw_yuyv timestamps config calib_file calib_points detect mjpeg packet)
jobs=${MOCAPI_FUZZ_JOBS:-$(nproc)}
build=$root/build/fuzz
binary() { # the fuzzer executable of target $1, and its build target
  case $1 in
    packet) echo "$build/tests/wire/wire_fuzz_packet wire_fuzz_packet" ;;
    *) echo "$build/tests/fuzz/fuzz_$1 fuzz_$1" ;;
  esac
}
cmake --preset fuzz >/dev/null
build_targets=()
for t in "${targets[@]}"; do read -r _ bt <<<"$(binary "$t")"; build_targets+=("$bt"); done
cmake --build "$build" -j "$jobs" --target "${build_targets[@]}" >/dev/null
[ "$build_only" = 1 ] && exit 0

# Seeds: files of the tree that each reader accepts, plus small generated takes' files.
seeds() {
  find "$root/tests/fuzz/inputs/$1" -type f 2>/dev/null
  case $1 in
    y4m|raw_yuyv) find "$root/tests" "$root/tools" -name '*.y4m' -size -2M 2>/dev/null | head -20
                         printf 'YUV4MPEG2 W4 H2 F30:1 Ip A1:1 C422\nFRAME\n%s' '0123456789abcdef' >"$2/tiny.y4m" ;;
    timestamps) find "$root/tests" "$root/tools" -name '*.ts' -size -1M 2>/dev/null | head -20
                printf '0\n33333\n66667\n' >"$2/three.ts" ;;
    config) find "$root" -path "$root/build" -prune -o -name 'mocapi.conf' -print -o -name '*.conf' -print | head -20 ;;
    calib_file) find "$root" -path "$root/build" -prune -o -name 'calib*.txt' -print | head -20 ;;
    calib_points) find "$root" -path "$root/build" -prune -o -name 'calib_points*.csv' -print | head -20
                  printf 'x,y,z,left_u,left_v,right_u,right_v\n0,0,0,1,2,3,4\n' >"$2/one.csv" ;;
    packet) # the worked example of PROTOCOL.md, raw and COBS-framed
            for block in raw framed; do
              sed -n "/<!-- golden:$block -->/,/^\`\`\`\$/p" "$root/firmware/PROTOCOL.md" | grep -E '^[0-9a-f ]+$' |
                python3 -c 'import sys; sys.stdout.buffer.write(bytes.fromhex(sys.stdin.read()))' >"$2/example-$block.bin"
            done ;;
  esac
}

fuzz_one() { # fuzz_one TARGET: runs it, prints one line, returns its status
  local t=$1 exe corpus crashes start
  read -r exe _ <<<"$(binary "$t")"
  corpus=$build/corpus/$t
  crashes=$build/crashes/$t
  mkdir -p "$corpus" "$crashes"
  seeds "$t" "$corpus" | while read -r f; do cp -n "$f" "$corpus/" 2>/dev/null || true; done
  start=$(date +%s)
  if ! "$exe" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=1024 \
       -artifact_prefix="$crashes/" -print_final_stats=1 "$corpus" >"$build/fuzz_$t.log" 2>&1; then
    echo "fuzz_$t: FAILED (see $build/fuzz_$t.log, inputs in $crashes)"
    tail -30 "$build/fuzz_$t.log"
    local f
    for f in "$crashes"/*; do
      [ -f "$f" ] || continue
      mkdir -p "$root/tests/fuzz/inputs/$t"
      cp "$f" "$root/tests/fuzz/inputs/$t/"
      echo "fuzz_$t: $(basename "$f") is now a regression input: tests/fuzz/inputs/$t/$(basename "$f") (commit it with the fix)"
    done
    return 1
  fi
  echo "fuzz_$t: ok, $(( $(date +%s) - start )) s, $(grep -o 'stat::number_of_executed_units: [0-9]*' "$build/fuzz_$t.log" | awk '{print $2}') runs, corpus $(ls "$corpus" | wc -l) inputs"
}

status=0
running=0
pids=()
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  pids+=($!)
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || status=1
    running=$((running - 1))
  fi
done
while [ "$running" -gt 0 ]; do
  wait -n || status=1
  running=$((running - 1))
done
exit $status
