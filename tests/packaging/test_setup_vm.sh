#!/usr/bin/env bash
# `mocapi setup` on real V4L2 nodes: runs inside the test VM (tools/vm, --setup vivid), whose
# two vivid instances stand in for two USB webcams. The guest has no udev daemon (and no
# udevadm): a device's ID_PATH comes from the /dev/v4l/by-path links the VM makes, its
# udev database entries are empty, so this checks the listing, the choice from stdin, the
# rule text and the configuration edit; the rule's effect (/dev/mocapi/cam-*) needs a real
# udev (firmware/src/app/README.md says how to check it on a board).
# Usage (in the guest): test_setup_vm.sh MOCAPI SOURCE_DIR
set -euo pipefail
mocapi=$1 src=$2
[ -n "${MOCAPI_VM:-}" ] || { echo "FAIL: not in the test VM (tools/vm/run.sh)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
example=$src/firmware/src/live/run.conf.example
cp "$example" "$tmp/mocapi.conf"
rules=$tmp/61-mocapi-cameras.rules
rule() { # ID_PATH NAME
	printf 'SUBSYSTEM=="video4linux", ATTR{index}=="0", ENV{ID_PATH}=="%s", SYMLINK+="mocapi/%s", GROUP="video"\n' "$1" "$2"
}
header='# mocapi cameras: written by `mocapi setup` (run it again to change them).
# Each camera'"'"'s capture node (ATTR{index} 0; a UVC camera'"'"'s second node carries metadata)
# gets a stable name under /dev/mocapi, matched by its USB port (ID_PATH) or serial (ID_SERIAL).'

# Interactive: the list offers the two capture nodes (not vivid's output nodes); camera 2 is
# chosen as the left one, 1 as the right, by port (the default), confirmed.
printf '2\n1\n\ny\n' | "$mocapi" setup --config "$tmp/mocapi.conf" --rules "$rules" >"$tmp/out" ||
	{ cat "$tmp/out"; fail "interactive setup"; }
cat "$tmp/out"
offered=$(grep -cE '^  [0-9]+\) /dev/video[0-9]+' "$tmp/out")
[ "$offered" = 2 ] || fail "setup offered $offered cameras, not vivid's 2 capture nodes"
v0=$(readlink -f /dev/v4l/by-path/platform-vivid-000-video-index0)
v1=$(readlink -f /dev/v4l/by-path/platform-vivid-001-video-index0)
grep -q "^  1) $v0 " "$tmp/out" && grep -q "^  2) $v1 " "$tmp/out" || fail "the list is not $v0, $v1"
{ echo "$header"; rule platform-vivid-001 cam-left; rule platform-vivid-000 cam-right; } >"$tmp/want"
cmp "$rules" "$tmp/want" || { diff "$tmp/want" "$rules"; fail "rules from the interactive run"; }
grep -q 'udevadm not found' "$tmp/out" || fail "no word on udevadm"

# The configuration: exactly the two device lines added, each in its camera's section.
[ "$(grep -v '^device = /dev/mocapi/cam-\(left\|right\)$' "$tmp/mocapi.conf")" = "$(cat "$example")" ] ||
	fail "setup changed more of the configuration than the two device lines"
sections=$(awk '/^\[/{s=$0} /^device = \/dev\/mocapi\//{print s, $3}' "$tmp/mocapi.conf" | tr '\n' ';')
[ "$sections" = "[camera.left] /dev/mocapi/cam-left;[camera.right] /dev/mocapi/cam-right;" ] ||
	fail "device lines in the wrong sections: $sections"

# Non-interactive, the other way round, by the by-path links; the rule is rewritten, the
# configuration already names the stable names.
"$mocapi" setup --left /dev/v4l/by-path/platform-vivid-000-video-index0 \
	--right /dev/v4l/by-path/platform-vivid-001-video-index0 --by path --yes \
	--config "$tmp/mocapi.conf" --rules "$rules" >"$tmp/out2" || { cat "$tmp/out2"; fail "setup --yes"; }
{ echo "$header"; rule platform-vivid-000 cam-left; rule platform-vivid-001 cam-right; } >"$tmp/want"
cmp "$rules" "$tmp/want" || { diff "$tmp/want" "$rules"; fail "rules from --left/--right"; }
grep -q 'configuration .*: already names them' "$tmp/out2" || fail "the configuration was rewritten"
# An output node (index 1) is refused, and nothing changes.
cp "$rules" "$tmp/rules.before"
if "$mocapi" setup --left /dev/v4l/by-path/platform-vivid-000-video-index1 \
	--right /dev/v4l/by-path/platform-vivid-001-video-index0 --yes --config "$tmp/mocapi.conf" \
	--rules "$rules" >"$tmp/out3" 2>&1; then
	fail "setup accepted vivid's output node"
fi
grep -q 'not the capture node (index 0)' "$tmp/out3" || { cat "$tmp/out3"; fail "no reason given"; }
cmp -s "$rules" "$tmp/rules.before" || fail "a refused setup changed the rules"
# By serial: vivid has no udev serial, and setup says so.
if "$mocapi" setup --left "$v0" --right "$v1" --by serial --yes --config "$tmp/mocapi.conf" \
	--rules "$rules" >"$tmp/out4" 2>&1; then
	fail "setup --by serial without serials"
fi
grep -q 'udev knows no ID_SERIAL' "$tmp/out4" || { cat "$tmp/out4"; fail "no reason given"; }
echo "ok: setup on vivid (interactive and --yes; rules and config checked)"
