#include "hal/files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace mocapi::hal {

namespace {

FileKind kindOf(mode_t m)
{
	if (S_ISREG(m))
		return FileKind::kRegular;
	if (S_ISDIR(m))
		return FileKind::kDirectory;
	if (S_ISFIFO(m))
		return FileKind::kFifo;
	if (S_ISCHR(m))
		return FileKind::kCharDevice;
	if (S_ISBLK(m))
		return FileKind::kBlockDevice;
	if (S_ISSOCK(m))
		return FileKind::kSocket;
	return FileKind::kOther;
}

FileInfo infoOf(const struct stat &st)
{
	FileInfo i;
	i.kind = kindOf(st.st_mode);
	i.device = uint64_t(st.st_dev);
	i.inode = uint64_t(st.st_ino);
	i.size = i.kind == FileKind::kRegular ? uint64_t(st.st_size) : 0;
	return i;
}

// Registered temporaries: a singly linked list that only grows. The signal handler walks
// it reading only `live` and `path`, so a node is published (live = true) after its path is
// written and retired (live = false) before its path may be reused.
struct TempNode {
	std::atomic<bool> live{false};
	char *path = nullptr;
	size_t capacity = 0;
	TempNode *next = nullptr;
};
std::atomic<TempNode *> gTemps{nullptr};
std::atomic<int> gPending{0};
bool gHandlersInstalled = false;

extern "C" void removeTempsAndReraise(int sig)
{
	const int saved = errno;
	for (TempNode *n = gTemps.load(); n; n = n->next)
		if (n->live.load())
			::unlink(n->path);
	errno = saved;
	::signal(sig, SIG_DFL);
	::raise(sig);
}

void installHandlers()
{
	if (gHandlersInstalled)
		return;
	gHandlersInstalled = true;
	for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
		struct sigaction old = {};
		if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN)
			continue; // started with the signal ignored (nohup): keep it so
		struct sigaction sa = {};
		sa.sa_handler = removeTempsAndReraise;
		sigemptyset(&sa.sa_mask);
		::sigaction(sig, &sa, nullptr);
	}
}

void registerTemp(const std::string &path)
{
	installHandlers();
	const size_t need = path.size() + 1;
	for (TempNode *n = gTemps.load(); n; n = n->next) {
		if (!n->live.load() && n->capacity >= need) {
			std::memcpy(n->path, path.c_str(), need);
			n->live.store(true);
			++gPending;
			return;
		}
	}
	auto *n = new TempNode;
	n->path = new char[need];
	n->capacity = need;
	std::memcpy(n->path, path.c_str(), need);
	n->live.store(true);
	n->next = gTemps.load();
	gTemps.store(n);
	++gPending;
}

void forgetTemp(const std::string &path)
{
	for (TempNode *n = gTemps.load(); n; n = n->next) {
		if (n->live.load() && path == n->path) {
			n->live.store(false);
			--gPending;
			return;
		}
	}
}

} // namespace

FileInfo fileInfo(const std::string &path)
{
	struct stat st = {};
	if (::stat(path.c_str(), &st) != 0) {
		FileInfo i;
		i.error = errno;
		return i;
	}
	return infoOf(st);
}

const char *kindName(FileKind kind)
{
	switch (kind) {
	case FileKind::kMissing: return "missing";
	case FileKind::kRegular: return "a regular file";
	case FileKind::kDirectory: return "a directory";
	case FileKind::kFifo: return "a FIFO (named pipe)";
	case FileKind::kCharDevice: return "a character device";
	case FileKind::kBlockDevice: return "a block device";
	case FileKind::kSocket: return "a socket";
	case FileKind::kOther: return "not a regular file";
	}
	return "?";
}

std::string errorText(int err)
{
	return std::strerror(err);
}

std::FILE *openRegularForReading(const std::string &path, FileInfo *info, std::string *err)
{
	const FileInfo pre = fileInfo(path);
	if (pre.kind == FileKind::kMissing) {
		*err = path + ": cannot open: " + errorText(pre.error);
		return nullptr;
	}
	if (pre.kind != FileKind::kRegular) {
		*err = path + ": is " + kindName(pre.kind) + ", not a regular file";
		return nullptr;
	}
	const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0) {
		*err = path + ": cannot open: " + errorText(errno);
		return nullptr;
	}
	struct stat st = {};
	if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
		*err = path + ": is " + kindName(kindOf(st.st_mode)) + ", not a regular file";
		::close(fd);
		return nullptr;
	}
	// Regular files ignore O_NONBLOCK for reads; clear it anyway so stdio sees plain reads.
	const int flags = ::fcntl(fd, F_GETFL);
	if (flags >= 0)
		(void)::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
	std::FILE *f = ::fdopen(fd, "rb");
	if (!f) {
		*err = path + ": cannot open: " + errorText(errno);
		::close(fd);
		return nullptr;
	}
	if (info)
		*info = infoOf(st);
	return f;
}

bool createTempBeside(const std::string &dir, const std::string &base, std::string *tmpPath,
		      std::string *err)
{
	std::string name = (dir.empty() ? std::string(".") : dir) + "/." + base + ".XXXXXX";
	std::string buf = name + ".tmp";
	// The stop signals wait until the new file is registered: one landing between
	// mkstemps and registerTemp would leave the file behind.
	sigset_t stops, old;
	sigemptyset(&stops);
	for (int sig : {SIGINT, SIGTERM, SIGHUP})
		sigaddset(&stops, sig);
	::pthread_sigmask(SIG_BLOCK, &stops, &old);
	// mkstemps keeps the ".tmp" suffix after the random part.
	const int fd = ::mkstemps(buf.data(), 4);
	if (fd < 0) {
		const int e = errno;
		::pthread_sigmask(SIG_SETMASK, &old, nullptr);
		*err = dir + "/" + base + ": cannot create a file in " + (dir.empty() ? "." : dir) +
		       ": " + errorText(e);
		return false;
	}
	// mkstemp makes 0600; outputs get the usual 0666 less the umask.
	const mode_t mask = ::umask(0);
	::umask(mask);
	(void)::fchmod(fd, 0666 & ~mask);
	::close(fd);
	registerTemp(buf);
	::pthread_sigmask(SIG_SETMASK, &old, nullptr);
	*tmpPath = buf;
	return true;
}

bool commitTemp(const std::string &tmpPath, const std::string &target, std::string *err)
{
	if (::rename(tmpPath.c_str(), target.c_str()) != 0) {
		*err = target + ": cannot rename " + tmpPath + " over it: " + errorText(errno);
		return false;
	}
	forgetTemp(tmpPath);
	return true;
}

void discardTemp(const std::string &tmpPath)
{
	::unlink(tmpPath.c_str());
	forgetTemp(tmpPath);
}

int pendingTemps()
{
	return gPending.load();
}

std::string executableDir()
{
	char buf[4096];
	const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
	if (n <= 0)
		return "";
	std::string p(buf, size_t(n));
	const size_t slash = p.rfind('/');
	return slash == std::string::npos ? "" : p.substr(0, slash);
}

bool isDirectory(const std::string &path)
{
	struct stat sb {};
	return ::stat(path.c_str(), &sb) == 0 && S_ISDIR(sb.st_mode);
}

} // namespace mocapi::hal
