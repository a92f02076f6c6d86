#!/bin/busybox sh
# /init of the test VM (tools/vm/README.md). tools/vm/run.sh appends it to the initramfs that
# tools/vm/prepare.sh made (busybox, modules, <set>.load files listing each module set in load
# order) and shares a job folder over virtio-9p (tag "job"):
#   setup      shell variables: setup (module sets), param_<module> (insmod parameters),
#              root_mode (host: the share "root" is the whole root; arm64: "root" is the guest's
#              root and the share "host" is the host's /), gpio_label, gpio_lines
#   binds      host folders to mount at their own paths (arm64), one a line
#   rw         "TAG FOLDER" lines: host folders shared read-write (9p tag TAG) at their paths
#   job.sh     the command, run by /bin/sh inside the chroot, stdout and stderr on the virtio
#              console ports "out" and "err"
#   rc         written here: the command's exit status
# Inside the chroot the same script is /run/mocapi-vm/driver (see driver() below), so tests can
# remove and bring back a driver. Everything it reports goes to stderr, prefixed "vm:".
say() { echo "vm: $*" >&2; }

# load SET: insmods the set's modules in order (each module once), with param_<module>.
load() {
	local m p
	[ -r "$moddir/$1.load" ] || { say "no module set $1"; return 1; }
	for m in $(cat "$moddir/$1.load"); do
		[ -d "/sys/module/$m" ] && continue
		eval "p=\${param_$m:-}"
		# shellcheck disable=SC2086
		$bb insmod "$moddir/$m.ko" $p || { say "insmod $m $p failed"; return 1; }
	done
	case "$1" in gpio-sim) gpio_sim_up || return 1 ;; esac
}

# unload SET: removes the set's own driver (its shared dependencies stay).
unload() {
	case "$1" in
	vivid) $bb rmmod vivid ;;
	vimc) $bb rmmod vimc ;;
	gpio-sim)
		local c=/sys/kernel/config/gpio-sim/mocapi l
		if [ -d "$c" ]; then
			echo 0 >"$c/live"
			for l in "$c"/bank0/line*; do [ -d "$l" ] && rmdir "$l"; done
			rmdir "$c/bank0" "$c"
		fi
		$bb rmmod gpio_sim
		;;
	*) say "unload: unknown set $1"; return 1 ;;
	esac
}

# One simulated chip with named lines (configfs), described in $genv.
gpio_sim_up() {
	local c=/sys/kernel/config/gpio-sim/mocapi n=0 name chip dev
	mkdir "$c" "$c/bank0" || { say "gpio-sim: configfs"; return 1; }
	echo "$gpio_label" >"$c/bank0/label"
	for name in $gpio_lines; do
		mkdir "$c/bank0/line$n" && echo "$name" >"$c/bank0/line$n/name" || { say "gpio-sim: line $name"; return 1; }
		n=$((n + 1))
	done
	echo "$n" >"$c/bank0/num_lines"
	echo 1 >"$c/live" || { say "gpio-sim: cannot enable the chip"; return 1; }
	chip=$(cat "$c/bank0/chip_name")
	dev=$(cat "$c/dev_name")
	{
		echo "MOCAPI_VM_GPIO_CHIP=$chip"
		echo "MOCAPI_VM_GPIO_LABEL=$gpio_label"
		echo "MOCAPI_VM_GPIO_SIM=/sys/devices/platform/$dev/$chip"
	} >>"$genv"
}

# What udev would have done: the persistent V4L2 paths, and the device database entries that
# libcamera's enumerator waits for (empty files say "initialised"). All vivid instances hang
# off one platform device, so udev's by-path names would collide: they get names from the
# instance (its bus info platform:vivid-00N) instead, by-path/platform-vivid-00N-video-indexK and
# by-id/vivid-00N-video-indexK (index0 is the instance's capture node, index1 its output).
links() {
	local v path id name c
	rm -rf /dev/v4l
	for v in /sys/class/video4linux/video*; do
		[ -e "$v" ] || break
		path=$(readlink -f "$v/device")
		name=$(cat "$v/name")
		case "$name" in
		vivid-[0-9][0-9][0-9]-*)
			mkdir -p /dev/v4l/by-id /dev/v4l/by-path
			id=${name%%-vid-*}-video-index$(cat "$v/index")
			ln -sfn "../../${v##*/}" "/dev/v4l/by-id/$id"
			ln -sfn "../../${v##*/}" "/dev/v4l/by-path/platform-$id"
			continue
			;;
		esac
		case "$path" in /sys/devices/platform/*) id="platform-${path##*/}" ;; *) continue ;; esac
		mkdir -p /dev/v4l/by-path
		ln -sfn "../../${v##*/}" "/dev/v4l/by-path/$id-video-index$(cat "$v/index")"
	done
	mkdir -p "$r/run/udev/data"
	for c in /sys/dev/char/*; do
		: >"$r/run/udev/data/c${c##*/}"
	done
}

# Inside the chroot: /run/mocapi-vm/driver load|unload|reload SET, or links.
driver() {
	bb=/run/mocapi-vm/busybox moddir=/run/mocapi-vm/modules r="" genv=/dev/null
	. /run/mocapi-vm/setup
	case "${1:-} ${2:-}" in
	"load "?*) load "$2" && links ;;
	"unload "?*) unload "$2" && links ;;
	"reload "?*) unload "$2" && load "$2" && links ;;
	"links "*) links ;;
	*) say "usage: /run/mocapi-vm/driver load|unload|reload vivid|gpio-sim|vimc, or links"; return 2 ;;
	esac
}
case "$0" in */driver) driver "$@"; exit ;; esac

# ---- boot ----
/bin/busybox mkdir -p /usr/bin /usr/sbin /sbin
/bin/busybox --install -s
export PATH=/bin:/sbin:/usr/bin:/usr/sbin
bb="" moddir=/lib/modules genv=/job/guest.env
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

status=1
finish() {
	echo "$status" >/job/rc 2>/dev/null
	sync
	poweroff -f
	reboot -f
}
fail() { say "$*"; status=1; finish; }

load base || fail "the base modules did not load"
mkdir -p /job
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 job /job || fail "cannot mount the job share"
. /job/setup

# The command's output ports, found by name (udev would make /dev/virtio-ports/NAME).
port() {
	local p
	for p in /sys/class/virtio-ports/*; do
		[ "$(cat "$p/name" 2>/dev/null)" = "$1" ] && { echo "/dev/${p##*/}"; return 0; }
	done
	return 1
}
out=$(port out) && err=$(port err) || fail "no virtio console ports out/err"
# A port opens once at a time: fd 3 and 4 hold them for this script and the command.
exec 3>"$out" 4>"$err" 2>&4

mount -t configfs configfs /sys/kernel/config
ip link set lo up 2>/dev/null
hostname mocapi-vm

# ---- the root: a read-only 9p share with a tmpfs overlay ----
mkdir -p /mnt/lower /mnt/rw /mnt/root
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,ro,cache=loose root /mnt/lower ||
	fail "cannot mount the root share"
mount -t tmpfs -o mode=755 tmpfs /mnt/rw
mkdir -p /mnt/rw/root /mnt/rw/root.work
mount -t overlay overlay -o lowerdir=/mnt/lower,upperdir=/mnt/rw/root,workdir=/mnt/rw/root.work /mnt/root ||
	fail "cannot mount the overlay root"
r=/mnt/root
if [ "$root_mode" = arm64 ]; then
	# Host folders (the build and source trees) at their own paths, writable through overlays.
	mkdir -p /mnt/host
	mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,ro,cache=loose host /mnt/host ||
		fail "cannot mount the host share"
	i=0
	while IFS= read -r d; do
		[ -n "$d" ] || continue
		[ -d "/mnt/host$d" ] || fail "bind: $d is not a folder on the host"
		i=$((i + 1))
		mkdir -p "/mnt/rw/b$i" "/mnt/rw/b$i.work" "$r$d"
		mount -t overlay overlay -o "lowerdir=/mnt/host$d,upperdir=/mnt/rw/b$i,workdir=/mnt/rw/b$i.work" "$r$d" ||
			fail "bind: cannot mount $d"
	done </job/binds
fi
# --rw folders: the host's own, read-write, at their paths.
while read -r tag d; do
	[ -n "$tag" ] || continue
	mkdir -p "$r$d"
	mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 "$tag" "$r$d" || fail "rw: cannot mount $d"
done </job/rw
mount -t proc proc "$r/proc"
mount -t sysfs sysfs "$r/sys"
mount -t configfs configfs "$r/sys/kernel/config"
mount -o bind /dev "$r/dev"
mkdir -p "$r/dev/pts" "$r/dev/shm"
mount -t devpts -o gid=5,mode=620,ptmxmode=666 devpts "$r/dev/pts"
mount -t tmpfs -o mode=1777 tmpfs "$r/dev/shm"
mount -t tmpfs -o mode=755 tmpfs "$r/run"

# ---- drivers ----
: >"$genv"
for s in $setup; do
	load "$s" || fail "setup $s failed"
done
links

# /run/mocapi-vm in the chroot: the command, what it may read about the guest, the driver tool.
g=$r/run/mocapi-vm
mkdir -p "$g/modules"
cp /job/job.sh /job/setup "$genv" /bin/busybox "$g/"
sed '1s|.*|#!/run/mocapi-vm/busybox sh|' /init >"$g/driver"
chmod 755 "$g/driver"
mount -o bind,ro /lib/modules "$g/modules"

# ---- the command ----
env -i chroot "$r" /bin/sh /run/mocapi-vm/job.sh </dev/null >&3 2>&4 3>&- 4>&-
status=$?
finish
