#!/usr/bin/env bash
# Runs one command inside the test VM, with real kernel drivers (tools/vm/README.md):
#   tools/vm/run.sh [--arch amd64|arm64] [--timeout S] [--setup vivid,gpio-sim,vimc]
#                   [--param MODULE.KEY=VALUE]... [--bind DIR]... [--rw DIR]... [--mem MB]
#                   [--smp N] [--cpu MODEL] [--console] -- CMD ARGS...
# Boots Debian's kernel under qemu-system, loads the requested drivers, runs CMD in a chroot of
# the host's root (amd64) or of a Debian arm64 root with the host folders CMD needs (arm64),
# in the same working directory and environment, prints its stdout and stderr, and exits with
# its status. Exit 77 (one line on stderr) only when the VM cannot run here: no qemu-system for
# the guest, or no VM assets and tools/vm/prepare.sh could not make them. A timeout exits 124.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)

case "$(uname -m)" in aarch64) arch=arm64 ;; *) arch=amd64 ;; esac
timeout=300 setup="" mem=512 smp=1 cpu="" console=0
params=() binds=() rws=()
usage() { sed -n '2,14s/^# \{0,1\}//p' "$0" >&2; exit 2; }
while [ $# -gt 0 ]; do
	case "$1" in
	--arch) arch=$2; shift 2 ;;
	--timeout) timeout=$2; shift 2 ;;
	--setup) setup="$setup ${2//,/ }"; shift 2 ;;
	--param) params+=("$2"); shift 2 ;;
	--bind) binds+=("$(cd "$2" && pwd)"); shift 2 ;;
	--rw) rws+=("$(cd "$2" && pwd)"); shift 2 ;;
	--smp) smp=$2; shift 2 ;;
	--mem) mem=$2; shift 2 ;;
	--cpu) cpu=$2; shift 2 ;;
	--console) console=1; shift ;;
	--) shift; break ;;
	-h | --help) usage ;;
	*) echo "vm: unknown option $1" >&2; usage ;;
	esac
done
[ $# -gt 0 ] || usage
skip() { echo "vm: SKIP: $*" >&2; exit 77; }
# qemu appends the guest's output to our stdout and stderr: make our own writes to a regular
# file append too, so neither overwrites the other.
[ -f /proc/self/fd/1 ] && exec 1>>/proc/self/fd/1
[ -f /proc/self/fd/2 ] && exec 2>>/proc/self/fd/2

case "$arch" in
amd64) qemu=qemu-system-x86_64 ;;
arm64) qemu=qemu-system-aarch64 ;;
*) echo "vm: unknown arch $arch" >&2; exit 2 ;;
esac
command -v "$qemu" >/dev/null || skip "$qemu is not installed (bash tools/deps.sh vm)"

cache=${MOCAPI_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/mocapi-vm}/$arch
assets=$cache/current
ready() { [ -e "$assets/.complete" ] && { [ "$arch" != arm64 ] || [ -e "$cache/root/.complete" ]; }; }
if ! ready; then
	echo "vm: no $arch VM assets yet; running tools/vm/prepare.sh $arch" >&2
	bash "$here/prepare.sh" "$arch" >&2 || true
	ready || skip "no $arch VM assets and tools/vm/prepare.sh $arch could not make them (see above)"
fi

# ---- the job folder shared with the guest (init.sh describes its files) ----
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mocapi-vm.XXXXXX")
qpid=""
cleanup() { [ -n "$qpid" ] && kill "$qpid" 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
trap 'exit 130' INT TERM
job=$tmp/job
mkdir "$job"
sq() { local s=${1//\'/\'\\\'\'}; printf "'%s'" "$s"; } # single-quoted for sh

# Driver parameters the tests rely on (README: "What the guest has").
declare -A param=(
	# Two instances, each a video capture and a video output node; input 0 HDMI, input 1 a
	# webcam; output 0 HDMI, output 1 S-Video (HDMI out loops back to HDMI in).
	[vivid]="n_devs=2 node_types=0x101,0x101 num_inputs=2,2 input_types=0x03,0x03 num_outputs=2,2 output_types=0x01,0x01"
)
for p in "${params[@]}"; do
	m=${p%%.*}; m=${m//-/_}
	[ "$m" != "$p" ] || { echo "vm: --param $p: expected MODULE.KEY=VALUE" >&2; exit 2; }
	param[$m]="${param[$m]:-} ${p#*.}"
done
{
	echo "setup=$(sq "${setup# }")"
	for m in "${!param[@]}"; do echo "param_$m=$(sq "${param[$m]}")"; done
	echo "root_mode=$([ "$arch" = arm64 ] && echo arm64 || echo host)"
	echo "gpio_label=$(sq "${MOCAPI_VM_GPIO_LABEL:-vm-sim}")"
	echo "gpio_lines=$(sq "${MOCAPI_VM_GPIO_LINES:-GPIO17 GPIO27 GPIO22 GPIO23}")"
} >"$job/setup"

cwd=$PWD
if [ "$arch" = arm64 ]; then
	# The arm64 root has none of the host's folders: bind the repository, the working
	# directory and --bind folders (each writable through its own tmpfs overlay).
	binds=("$repo" "${binds[@]}")
	[ "$cwd" = / ] || binds+=("$cwd")
	printf '%s\n' "${binds[@]}" | awk '{ for (i in seen) if (index($0 "/", seen[i] "/") == 1) next; seen[NR] = $0; print }' >"$job/binds"
else
	: >"$job/binds"
fi
{
	while IFS= read -r name; do
		# TMPDIR names a host folder; the guest keeps its own /tmp.
		case "$name" in PWD | OLDPWD | SHLVL | _ | TMPDIR | BASH_* | *[!A-Za-z0-9_]*) continue ;; esac
		echo "export $name=$(sq "${!name}")"
	done < <(compgen -e)
	echo 'set -a; . /run/mocapi-vm/guest.env; set +a'
	echo "export MOCAPI_VM=$arch"
	echo "cd $(sq "$cwd") || exit 1"
	printf 'exec'
	for a in "$@"; do printf ' %s' "$(sq "$a")"; done
	echo
} >"$job/job.sh"

# Folders the guest writes through to the host (--rw), each its own read-write share.
: >"$job/rw"
rwfs=()
for i in "${!rws[@]}"; do
	echo "rw$i ${rws[$i]}" >>"$job/rw"
	rwfs+=(-virtfs "local,path=${rws[$i]},mount_tag=rw$i,security_model=none,multidevs=remap")
done

# ---- the initramfs: prepare.sh's (busybox, modules) with this /init appended ----
mkdir "$tmp/init"
cp "$here/init.sh" "$tmp/init/init"
chmod 755 "$tmp/init/init"
cp "$assets/initramfs.gz" "$tmp/initrd"
(cd "$tmp/init" && echo init | cpio -o -H newc --quiet -R 0:0 | gzip -1) >>"$tmp/initrd"

# ---- qemu ----
virtfs() { echo "local,path=$1,mount_tag=$2,security_model=none,multidevs=remap${3:+,$3}"; }
q=("$qemu" -nodefaults -no-reboot -display none -m "$mem" -smp "$smp"
	-serial "file:$tmp/console.log"
	-initrd "$tmp/initrd"
	-device virtio-serial-pci
	-chardev "file,id=out,path=/proc/self/fd/1,append=on" -device virtserialport,chardev=out,name=out
	-chardev "file,id=err,path=/proc/self/fd/2,append=on" -device virtserialport,chardev=err,name=err
	-virtfs "$(virtfs "$job" job)" "${rwfs[@]}")
append="${MOCAPI_VM_KERNEL_ARGS:-quiet} panic=-1 rdinit=/init"
if [ "$arch" = amd64 ]; then
	if [ -w /dev/kvm ] && [ -r /dev/kvm ]; then
		q+=(-accel kvm -cpu "${cpu:-host}")
	else
		q+=(-accel tcg -cpu "${cpu:-max}")
	fi
	# The decompressed ELF kernel boots through its PVH entry: no decompression under TCG.
	kernel=$assets/vmlinux
	[ -e "$kernel" ] || kernel=$assets/kernel
	q+=(-M pc -kernel "$kernel" -append "console=ttyS0 $append"
		-virtfs "$(virtfs / root readonly=on)")
else
	q+=(-M virt -accel tcg -cpu "${cpu:-cortex-a72}" -kernel "$assets/kernel" -append "console=ttyAMA0 $append"
		-virtfs "$(virtfs "$cache/root" root readonly=on)"
		-virtfs "$(virtfs / host readonly=on)")
fi

t0=$(date +%s%N)
timeout -k 5 "$timeout" "${q[@]}" </dev/null &
qpid=$!
qrc=0
wait "$qpid" || qrc=$?
qpid=""
ms=$((($(date +%s%N) - t0) / 1000000))
show_console() { echo "vm: --- guest console ($tmp/console.log) ---" >&2; tail -n "${1:-40}" "$tmp/console.log" >&2; }
[ "$console" = 1 ] && show_console 100000
if [ "$qrc" = 124 ] || [ "$qrc" = 137 ]; then
	show_console
	echo "vm: timed out after $timeout s" >&2
	exit 124
fi
if [ ! -s "$job/rc" ]; then
	show_console
	echo "vm: the guest stopped without an exit status (qemu exit $qrc)" >&2
	exit 1
fi
rc=$(cat "$job/rc")
[ -n "${MOCAPI_VM_TIMING:-}" ] && echo "vm: $arch guest ran ${ms} ms, exit $rc" >&2
exit "$rc"
