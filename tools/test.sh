#!/usr/bin/env bash
# The test command (README, .ci/run): installs what is missing, builds for the host and
# runs the whole suite with ctest; then the sanitizer and fuzz stages; then cross-builds for
# arm64 and armhf and runs the suites under qemu-user (see tools/cross/README.md). Set
# MOCAPI_NO_CROSS=1 to skip ARM, MOCAPI_NO_SANITIZE=1 to skip the sanitizer and fuzz stages.
#
# Sanitizer and fuzz stages (tools/fuzz/README.md):
#   asan   preset asan: GCC with ASan + UBSan (+ LeakSanitizer), -O1, building only the
#          programs of the tests it runs (target test-programs); runs every test but the
#          labels vm, packaging and viewer (the allocation guard, which replaces malloc,
#          runs in the host build only)
#   fuzz   preset fuzz: clang-14 libFuzzer targets (9), each for MOCAPI_FUZZ_SECONDS (default
#          30) seconds, MOCAPI_FUZZ_JOBS (default: the cores) at a time (tools/fuzz/run.sh); a
#          crash input fails the run and is copied into tests/fuzz/inputs/TARGET, whose
#          regression test (fuzz_regress_TARGET) runs it in every build
#
# ARM stages (each fails the run on any error; never zero tests, ctest noTestsAction=error):
#   arm64  preset rpi4: build everything, run ALL tests except label `slow` under
#          qemu-aarch64 -cpu cortex-a72 (the Pi 4's core: Armv8.2 code traps)
#   armhf  preset rpi3-armhf: build the programs of the tests it runs (target test-programs;
#          32-bit size_t, plain char unsigned), run the tests labelled dsp, checks, board and
#          packaging (MOCAPI_ARMHF_LABELS, a ctest -L regex) under qemu-arm -cpu max.
#          MOCAPI_ARMHF_LABELS=all builds everything and runs every test but `slow` there too.
# Both replay a take the host build rendered and replayed, and must write the same CSV bytes
# (tests/board, MOCAPI_REPLAY_REFERENCE).
# The test VM (tools/vm/README.md): its assets are prepared from Debian's archive before the
# host tests (amd64 guest) and the arm64 tests (arm64 guest); the tests labelled vm run in it.
# MOCAPI_NO_VM=1 leaves the VM out (no preparing, label vm excluded).
# Target-library sysroots (tools/sysroot/, needed by the cross builds: libpng, libgpiod,
# libcamera) are made first if sysroots/<arch> is missing (MOCAPI_SYSROOT_AUTO=0 to skip).
# Rendered takes are shared between the stages through build/take-cache (MOCAPI_TAKE_CACHE,
# tests/support/synth_take.hpp): the host tests render them natively, the asan and ARM stages
# copy them instead of running the synthesizer under ASan or qemu-user. Emptied at the start.
# Temporary files go to build/tmp (TMPDIR), emptied at the start: each test program removes
# its own folder there when it passes (tests/support/temp_dir.hpp), and a stage that leaves
# anything behind fails, naming it. Each stage's header shows the free disk space; the run
# needs about 8 GB (builds, sysroots, rendered takes) and refuses to start below 4 GB.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
free_gb() { df -Pk . | awk 'NR == 2 { printf "%.1f", $4 / 1048576 }'; }
if awk -v f="$(free_gb)" 'BEGIN { exit !(f < 4) }'; then
	echo "tools/test.sh: only $(free_gb) GB free on $(df -P . | awk 'NR == 2 { print $6 }'); the run needs about 8 GB" >&2
	exit 1
fi
bash tools/deps.sh "$([ "${MOCAPI_NO_CROSS:-0}" = 1 ] && echo dev || echo cross)"
export MOCAPI_TAKE_CACHE=$PWD/build/take-cache
rm -rf "$MOCAPI_TAKE_CACHE"
mkdir -p "$MOCAPI_TAKE_CACHE"
export TMPDIR=$PWD/build/tmp
rm -rf "$TMPDIR"
mkdir -p "$TMPDIR"

timings=()
stage_start=$SECONDS
stage() { # stage "title": closes the previous stage's timer, prints a header
	if [ -n "${stage_name:-}" ]; then
		timings+=("$(printf '%5ds  %s' $((SECONDS - stage_start)) "$stage_name")")
	fi
	stage_name=$1
	stage_start=$SECONDS
	[ -n "$1" ] && echo && echo "== $1 ($(free_gb) GB free)"
	return 0
}
leftovers() { # after a test stage: nothing may stay in TMPDIR
	if [ -n "$(ls -A "$TMPDIR")" ]; then
		echo "== the tests left files in $TMPDIR:"
		find "$TMPDIR" -maxdepth 2 | head -20
		return 1
	fi
}
summary() {
	stage ""
	echo
	echo "== stage timings"
	printf '%s\n' "${timings[@]}"
}
trap 'rc=$?; [ $rc -ne 0 ] && echo "== FAILED in stage: ${stage_name:-?} (exit $rc)"; summary' EXIT

stage "host build"
cmake --preset host >/dev/null
cmake --build --preset host -j "$jobs"
vm_filter=()
if [ "${MOCAPI_NO_VM:-0}" = 1 ]; then
	vm_filter=(-LE '^vm$')
else
	stage "VM assets amd64 (tools/vm/prepare.sh)"
	bash tools/vm/prepare.sh amd64
fi
stage "host tests"
ctest --preset host -j "$jobs" "${vm_filter[@]}"
leftovers

if [ "${MOCAPI_NO_SANITIZE:-0}" != 1 ]; then
	stage "asan build (preset asan: ASan + UBSan, -O1 -g1, target test-programs)"
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j "$jobs" --target test-programs
	stage "asan tests (all but labels vm, packaging, viewer)"
	ctest --preset asan -j "$jobs"
	leftovers
	stage "fuzz build (preset fuzz: clang-14, libFuzzer + ASan + UBSan)"
	bash tools/fuzz/run.sh --build
	stage "fuzz runs (tools/fuzz/run.sh: ${MOCAPI_FUZZ_SECONDS:-30} s a target, ${MOCAPI_FUZZ_JOBS:-$jobs} at a time)"
	MOCAPI_FUZZ_JOBS=${MOCAPI_FUZZ_JOBS:-$jobs} bash tools/fuzz/run.sh "${MOCAPI_FUZZ_SECONDS:-30}"
fi

[ "${MOCAPI_NO_CROSS:-0}" = 1 ] && exit 0

# The ARM builds must replay a take to the same bytes as the host (tests/board: the take is
# rendered, calibrated and replayed here once, by the host build).
stage "reference replay on the host (for the ARM byte checks)"
ref=$PWD/build/host/replay-ref
rm -rf "$ref"
build/host/tools/synth/mocapi-synth -o "$ref/take" --bvh 002_10 --background coffee --calib-points 8 \
	--cam-distance 1700 --chroma 420jpeg --exposure-drift 0.15 --frames 120 -q
build/host/firmware/mocapi calibrate "$ref/take" >/dev/null
build/host/firmware/mocapi replay "$ref/take" --csv "$ref/host.csv" --no-progress >/dev/null

if [ "${MOCAPI_SYSROOT_AUTO:-1}" = 1 ]; then
	for arch in arm64 armhf; do
		if [ ! -e "sysroots/$arch/.mocapi-sysroot" ] || [ ! -e "sysroots/$arch/.mocapi-shlibs" ]; then
			stage "sysroot $arch (tools/sysroot/make-sysroot.sh)"
			bash tools/sysroot/make-sysroot.sh "$arch"
		fi
	done
fi

stage "arm64 cross build (preset rpi4, aarch64-linux-gnu)"
cmake --preset rpi4 -DMOCAPI_REPLAY_REFERENCE="$ref" >/dev/null
cmake --build --preset rpi4 -j "$jobs"
if [ "${MOCAPI_NO_VM:-0}" != 1 ]; then
	stage "VM assets arm64 (tools/vm/prepare.sh)"
	bash tools/vm/prepare.sh arm64
fi
stage "arm64 tests under qemu-aarch64, label vm in the arm64 VM (all except label slow)"
ctest --preset rpi4 -j "$jobs" "${vm_filter[@]}"
leftovers

stage "armhf cross build (preset rpi3-armhf, arm-linux-gnueabihf)"
labels=${MOCAPI_ARMHF_LABELS:-^(dsp|checks|board|packaging)$}
if [ "$labels" = all ]; then
	cmake --preset rpi3-armhf -DMOCAPI_REPLAY_REFERENCE="$ref" -DMOCAPI_TEST_PROGRAMS_LABELS= >/dev/null
	cmake --build --preset rpi3-armhf -j "$jobs"
else
	cmake --preset rpi3-armhf -DMOCAPI_REPLAY_REFERENCE="$ref" -DMOCAPI_TEST_PROGRAMS_LABELS="$labels" >/dev/null
	cmake --build --preset rpi3-armhf -j "$jobs" --target test-programs
fi
if [ "$labels" = all ]; then
	stage "armhf tests under qemu-arm (all except label slow)"
	ctest --preset rpi3-armhf -j "$jobs"
	leftovers
else
	stage "armhf tests under qemu-arm (labels $labels)"
	ctest --preset rpi3-armhf -j "$jobs" -L "$labels"
	leftovers
fi
