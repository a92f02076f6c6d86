# Sourced (bash) by tools/sysroot/make-sysroot.sh and tools/vm/prepare.sh: apt with a PRIVATE
# configuration and state under one directory (sources list, lists, cache, an empty dpkg
# status), so the host's package set, architectures and apt configuration are never changed
# and no root is needed.
#
#   private_apt_mirrors MIRROR SECURITY   sets $mirror and $security: the arguments when given
#                                         (the callers' MOCAPI_*_MIRROR/SECURITY), else the
#                                         host's Debian mirrors (deb822 "URIs:" or one-line "deb"
#                                         sources), else deb.debian.org; and $keyring
#   private_apt_dirs DIR                  makes DIR's apt layout (etc, state/lists, cache)
#   private_apt_sources DIR ARCHS         writes DIR/etc/sources.list: bookworm, -updates and
#                                         -security main for ARCHS (comma-separated)
#   private_apt_options DIR               sets the array $apt_common: the -o options that point
#                                         apt at DIR (plus no locking, no recommends)
# The callers add the architecture options and check that $keyring is readable.

private_apt_host_uris() {
	cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources 2>/dev/null |
		sed -n -e 's/^URIs:[[:space:]]*//p' -e 's/^deb[[:space:]]\+\(\[[^]]*\][[:space:]]\+\)\?\([^[:space:]]\+\).*/\2/p' |
		tr ' ' '\n' | grep -E '^(https?|file)://' || true
}

private_apt_mirrors() {
	mirror=${1:-$(private_apt_host_uris | grep -E '/debian/?$' | head -n1)}
	mirror=${mirror:-http://deb.debian.org/debian}
	security=${2:-$(private_apt_host_uris | grep -E '/debian-security/?$' | head -n1)}
	security=${security:-http://deb.debian.org/debian-security}
	keyring=/usr/share/keyrings/debian-archive-keyring.gpg
}

private_apt_dirs() {
	mkdir -p "$1"/{etc/sources.list.d,etc/preferences.d,state/lists/partial,cache/archives/partial}
}

private_apt_sources() {
	cat >"$1/etc/sources.list" <<LIST
deb [arch=$2 signed-by=$keyring] $mirror bookworm main
deb [arch=$2 signed-by=$keyring] $mirror bookworm-updates main
deb [arch=$2 signed-by=$keyring] $security bookworm-security main
LIST
}

private_apt_options() {
	apt_common=(
		-o "Dir::Etc::SourceList=$1/etc/sources.list"
		-o "Dir::Etc::SourceParts=$1/etc/sources.list.d"
		-o "Dir::Etc::Preferences=$1/etc/preferences"
		-o "Dir::Etc::PreferencesParts=$1/etc/preferences.d"
		-o "Dir::State=$1/state" -o "Dir::State::status=$1/state/status"
		-o "Dir::Cache=$1/cache"
		-o "Debug::NoLocking=1" -o "APT::Install-Recommends=0" -o "APT::Get::List-Cleanup=0"
	)
	# As root apt would try to drop to the _apt user, which may not be able to write into DIR.
	[ "$(id -u)" -eq 0 ] && apt_common+=(-o "APT::Sandbox::User=root")
	return 0
}
