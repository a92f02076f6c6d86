#!/usr/bin/env bash
# check_gtest_main.sh [EMULATOR ARGS...] PROBE: the exit codes of tests/support/gtest_main.cpp
# on planted outcomes (gtest_main_probe.cpp): 0 for a pass, 77 for a skip, a failure (neither 0
# nor 77) for a suite whose set-up failed, alone or beside a skip. Then the temporary folder
# (support/temp_dir.hpp): gone after a pass, kept after a failure.
set -u
cmd=("$@")
failures=0
TMPDIR=$(mktemp -d "${TMPDIR:-/tmp}/mocapi-gtest-main.XXXXXX")
export TMPDIR
trap 'rm -rf "$TMPDIR"' EXIT
check() { # check WANT FILTER: WANT is 0, 77 or "fail"
	"${cmd[@]}" --gtest_filter="$2" >/dev/null 2>&1
	local rc=$?
	local ok=0
	case $1 in
	fail) [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ] && ok=1 ;;
	*) [ "$rc" -eq "$1" ] && ok=1 ;;
	esac
	if [ $ok -eq 1 ]; then
		echo "ok: $2 -> exit $rc"
	else
		echo "FAIL: $2 -> exit $rc, want $1"
		failures=$((failures + 1))
	fi
}
check 0 'ProbePasses.*'
check 77 'ProbeSkips.*'
check fail 'ProbeSetUpFails.*'
check fail 'ProbeSkips.*:ProbeSetUpFails.*'
check 0 'ProbePasses.*:ProbeSkips.*'
check fail 'ProbeFails.*'
temps() { # temps WANT DESCRIPTION: how many files the runs left under TMPDIR
	local n
	n=$(find "$TMPDIR" -type f | wc -l)
	if [ "$n" -eq "$1" ]; then
		echo "ok: $2 -> $n files left"
	else
		echo "FAIL: $2 -> $n files left, want $1"
		find "$TMPDIR" -type f
		failures=$((failures + 1))
	fi
}
# Each passing run above removed its folder; the one failing run kept its file.
temps 1 "temporary folders after the runs"
find "$TMPDIR" -mindepth 1 -delete
MOCAPI_KEEP_TEMP=1 "${cmd[@]}" --gtest_filter='ProbePasses.*' >/dev/null 2>&1
temps 1 "a pass with MOCAPI_KEEP_TEMP=1"
exit $((failures > 0))
