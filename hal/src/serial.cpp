#include "hal/serial.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include "hal/clock.hpp"

namespace mocapi::hal {

namespace detail {
int setBaudTermios2(int fd, unsigned baud);
unsigned getBaudTermios2(int fd);
} // namespace detail

namespace {

struct BaudConstant {
	uint32_t rate;
	speed_t code;
};

// The rates <termios.h> names on Linux (B1000000.. B4000000 where the C library has them).
constexpr BaudConstant kBauds[] = {
    {9600, B9600},     {19200, B19200},   {38400, B38400},     {57600, B57600},
    {115200, B115200}, {230400, B230400}, {460800, B460800},   {500000, B500000},
    {576000, B576000}, {921600, B921600},
#ifdef B1000000
    {1000000, B1000000}, {1152000, B1152000}, {1500000, B1500000}, {2000000, B2000000},
#endif
#ifdef B2500000
    {2500000, B2500000}, {3000000, B3000000}, {3500000, B3500000}, {4000000, B4000000},
#endif
};

std::string errnoText(const std::string &what, int e)
{
	return what + ": " + std::strerror(e);
}

} // namespace

SerialPort::~SerialPort()
{
	close();
}

bool SerialPort::open(const std::string &path, uint32_t baud, std::string *err)
{
	close();
	const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0) {
		*err = errnoText(path, errno);
		return false;
	}
	termios t{};
	if (tcgetattr(fd, &t) != 0) {
		*err = errnoText(path + ": not a serial device", errno);
		::close(fd);
		return false;
	}
	cfmakeraw(&t);
	t.c_cflag &= ~tcflag_t(CSIZE | PARENB | CSTOPB | CRTSCTS);
	t.c_cflag |= CS8 | CLOCAL | CREAD;
	t.c_iflag &= ~tcflag_t(IXON | IXOFF | IXANY);
	t.c_cc[VMIN] = 0;
	t.c_cc[VTIME] = 0;
	bool standard = false;
	for (const BaudConstant &b : kBauds) {
		if (b.rate == baud) {
			cfsetispeed(&t, b.code);
			cfsetospeed(&t, b.code);
			standard = true;
		}
	}
	if (tcsetattr(fd, TCSANOW, &t) != 0) {
		*err = errnoText(path + ": cannot set raw 8N1", errno);
		::close(fd);
		return false;
	}
	if (!standard) {
		const int r = detail::setBaudTermios2(fd, baud);
		if (r != 0) {
			*err = errnoText(path + ": baud " + std::to_string(baud) + " not supported", -r);
			::close(fd);
			return false;
		}
	}
	tcflush(fd, TCIOFLUSH);
	fd_ = fd;
	return true;
}

void SerialPort::close()
{
	if (fd_ >= 0) {
		::close(fd_);
		fd_ = -1;
	}
}

long SerialPort::write(const uint8_t *data, size_t n)
{
	if (fd_ < 0)
		return -EBADF;
	for (;;) {
		const ssize_t r = ::write(fd_, data, n);
		if (r >= 0)
			return long(r);
		if (errno != EINTR)
			return -long(errno == EWOULDBLOCK ? EAGAIN : errno);
	}
}

long SerialPort::read(uint8_t *data, size_t cap)
{
	if (fd_ < 0)
		return -EBADF;
	for (;;) {
		const ssize_t r = ::read(fd_, data, cap);
		if (r >= 0)
			return long(r);
		if (errno != EINTR)
			return -long(errno == EWOULDBLOCK ? EAGAIN : errno);
	}
}

bool SerialPort::waitReadable(int timeoutMs)
{
	if (fd_ < 0)
		return false;
	pollfd p{fd_, POLLIN, 0};
	return ::poll(&p, 1, timeoutMs) > 0;
}

uint32_t SerialPort::baud() const
{
	if (fd_ < 0)
		return 0;
	if (const unsigned b = detail::getBaudTermios2(fd_))
		return b;
	termios t{};
	if (tcgetattr(fd_, &t) != 0)
		return 0;
	const speed_t s = cfgetospeed(&t);
	for (const BaudConstant &b : kBauds)
		if (b.code == s)
			return b.rate;
	return 0;
}

bool parseSerialSpec(const std::string &spec, uint32_t defaultBaud, std::string *path,
		     uint32_t *baud)
{
	const size_t at = spec.rfind('@');
	if (at == std::string::npos) {
		*path = spec;
		*baud = defaultBaud;
		return !spec.empty();
	}
	*path = spec.substr(0, at);
	const std::string b = spec.substr(at + 1);
	char *end = nullptr;
	const unsigned long v = std::strtoul(b.c_str(), &end, 10);
	if (b.empty() || *end != '\0' || v == 0 || v > 100000000ul || path->empty())
		return false;
	*baud = uint32_t(v);
	return true;
}

bool SerialSender::open(const std::string &path, uint32_t baud, std::string *err)
{
	path_ = path;
	baud_ = baud;
	inflightLen_ = inflightOff_ = waitingLen_ = 0;
	if (!port_.open(path, baud, err))
		return false;
	// A leading delimiter ends whatever the receiver had of an earlier session's frame.
	inflight_[0] = 0x00;
	inflightLen_ = 1;
	pump();
	return true;
}

void SerialSender::lose(int err, uint64_t nowNs)
{
	stats_.lastErrno = err;
	stats_.deviceLost++;
	const bool delimiterOnly = inflightLen_ == 1 && inflight_[0] == 0x00;
	stats_.dropLost += (inflightLen_ && !delimiterOnly ? 1 : 0) + (waitingLen_ ? 1 : 0);
	inflightLen_ = inflightOff_ = waitingLen_ = 0;
	port_.close();
	backoffNs_ = kFirstBackoffNs;
	retryAtNs_ = nowNs + backoffNs_;
}

void SerialSender::pump()
{
	while (inflightLen_ > 0 && port_.isOpen()) {
		const long r = port_.write(inflight_ + inflightOff_, inflightLen_ - inflightOff_);
		if (r < 0) {
			if (r == -EAGAIN) {
				stats_.wouldBlock++;
				return;
			}
			lose(int(-r), lastNowNs_);
			return;
		}
		inflightOff_ += size_t(r);
		stats_.bytesWritten += uint64_t(r);
		if (inflightOff_ < inflightLen_) {
			stats_.wouldBlock++; // a short write: the buffer is full
			return;
		}
		if (!(inflightLen_ == 1 && inflight_[0] == 0x00))
			stats_.packetsSent++;
		inflightLen_ = inflightOff_ = 0;
		if (waitingLen_) {
			std::memcpy(inflight_, waiting_, waitingLen_);
			inflightLen_ = waitingLen_;
			waitingLen_ = 0;
		}
	}
}

void SerialSender::service(uint64_t nowNs)
{
	lastNowNs_ = nowNs;
	if (!port_.isOpen()) {
		if (path_.empty() || nowNs < retryAtNs_)
			return;
		std::string err;
		if (!port_.open(path_, baud_, &err)) {
			stats_.reopenFailures++;
			stats_.lastErrno = errno;
			backoffNs_ = backoffNs_ * 2 > kMaxBackoffNs ? kMaxBackoffNs : backoffNs_ * 2;
			retryAtNs_ = nowNs + backoffNs_;
			return;
		}
		stats_.reopens++;
		backoffNs_ = kFirstBackoffNs;
		inflight_[0] = 0x00;
		inflightLen_ = 1;
		inflightOff_ = 0;
	}
	pump();
}

void SerialSender::send(const uint8_t *packet, size_t n, uint64_t nowNs)
{
	service(nowNs);
	if (!port_.isOpen()) {
		stats_.dropNotOpen++;
		return;
	}
	if (n > kMaxPacket || n == 0) {
		stats_.dropSuperseded++;
		return;
	}
	if (inflightLen_ == 0) {
		std::memcpy(inflight_, packet, n);
		inflightLen_ = n;
		inflightOff_ = 0;
	} else {
		if (waitingLen_)
			stats_.dropSuperseded++;
		std::memcpy(waiting_, packet, n);
		waitingLen_ = n;
	}
	pump();
}

bool SerialSender::flush(uint64_t timeoutNs)
{
	const uint64_t end = monotonicNs() + timeoutNs;
	for (;;) {
		service(monotonicNs());
		if (inflightLen_ == 0 || !port_.isOpen())
			return inflightLen_ == 0;
		const uint64_t now = monotonicNs();
		if (now >= end)
			return false;
		pollfd p{port_.fd(), POLLOUT, 0};
		(void)::poll(&p, 1, int((end - now) / 1000000 + 1));
	}
}

} // namespace mocapi::hal
