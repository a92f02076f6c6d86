#!/usr/bin/env bash
# aarch64 instructions per frame, under qemu-user with a counting TCG plugin:
#   tools/bench/count-instructions-arm.sh TAKE [MOCAPI_ARM64 [FRAMES]]
# (defaults build/rpi4/firmware/mocapi, 10 frames). Builds tools/bench/qemu_insn.c with the
# host compiler, then runs the arm64 `mocapi bench TAKE --frames FRAMES --seconds 0` four
# times under qemu-aarch64 with it: --only detect with 1 and 3 passes, --only pipeline with
# 1 and 3 passes. Start-up (loading, learning the background) is the same in each pair, so
# the difference is exactly two more passes over the frames:
#   detect    (I3 - I1) / (2 passes * 2 views * FRAMES)   per camera frame
#   pipeline  (I3 - I1) / (2 passes * FRAMES)             per stereo frame (one thread)
# The count covers everything those passes run (libc's memset included), on one guest
# thread, so it is exact. Libraries come from the cross C library (-L /usr/aarch64-linux-gnu)
# and the sysroot (MOCAPI_SYSROOT, default sysroots/arm64; tools/cross/README.md).
# MOCAPI_SIMD=portable|neon picks the kernel (firmware/src/app/README.md).
# MOCAPI_SYMBOLS=N also prints the N functions with the most instructions of each part's
# difference (the plugin's per-symbol counters, same division), a load-free aarch64 profile.
set -euo pipefail
cd "$(dirname "$0")/../.."
take=${1:?usage: count-instructions-arm.sh TAKE [MOCAPI_ARM64 [FRAMES]]}
mocapi=${2:-build/rpi4/firmware/mocapi}
frames=${3:-10}
sysroot=${MOCAPI_SYSROOT:-sysroots/arm64}
command -v qemu-aarch64 >/dev/null || { echo "count-instructions-arm: qemu-aarch64 not installed (qemu-user)" >&2; exit 1; }
[ -x "$mocapi" ] || { echo "count-instructions-arm: $mocapi not built (cmake --preset rpi4)" >&2; exit 1; }
tmp=$(mktemp -d /tmp/mocapi-count-arm.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cc -shared -fPIC -O2 -o "$tmp/libinsn.so" tools/bench/qemu_insn.c
ldpath=$(realpath -m "$sysroot/usr/lib/aarch64-linux-gnu"):$(realpath -m "$sysroot/lib/aarch64-linux-gnu")

# run PART PASSES: prints the instruction count of one bench run; leaves its output in $tmp/log.
run() {
	qemu-aarch64 -L /usr/aarch64-linux-gnu -E "LD_LIBRARY_PATH=$ldpath" -plugin "$tmp/libinsn.so$plugopt" \
		"$mocapi" bench "$take" --frames "$frames" --passes "$2" --seconds 0 --only "$1" \
		>"$tmp/log" 2>"$tmp/err" || { cat "$tmp/log" "$tmp/err" >&2; exit 1; }
	sed -n 's/^sym: //p' "$tmp/err" >"$tmp/sym$2"
	sed -n 's/^insns: //p' "$tmp/err"
}
symbols=${MOCAPI_SYMBOLS:-0}
plugopt=
if [ "$symbols" -gt 0 ]; then plugopt=,symbols=on; fi
# top CALLS: the functions with the most instructions in (3 passes - 1 pass) / CALLS.
top() {
	awk -v calls="$1" 'FNR == NR { one[$2] = $1; next } { d = $1 - one[$2]; if (d > 0) printf "%12d %s\n", d / calls, $2 }' \
		"$tmp/sym1" "$tmp/sym3" | sort -rn | head -n "$symbols" | c++filt | cut -c1-140 | sed 's/^/    /'
}
for part in detect pipeline; do
	i1=$(run "$part" 1)
	i3=$(run "$part" 3)
	n=$(sed -n 's/^frames: \([0-9]*\) of.*/\1/p' "$tmp/log")
	kernel=$(sed -n 's/^detect: .*, \([a-z0-9]*\) kernel$/\1/p' "$tmp/log")
	if [ "$part" = detect ]; then calls=$((4 * n)); else calls=$((2 * n)); fi
	echo "$part: $(((i3 - i1) / calls)) aarch64 instructions per frame ($((i3 - i1)) over $calls, $kernel kernel)"
	if [ "$symbols" -gt 0 ]; then top "$calls"; fi
done
