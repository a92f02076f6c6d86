#pragma once
// Serial lines: a tty (USB CDC gadget, USB-UART adapter, UART) in raw mode, 8N1, no flow
// control, non-blocking.
//
// SerialPort is the device itself (open by path, e.g. a stable /dev/serial/by-id/... link;
// read, write, wait). SerialSender sends whole packets through a SerialPort without ever
// blocking the caller: the packet being written is always finished (a receiver never sees
// half a packet followed by another), one newer packet waits behind it, and a still newer
// one replaces the waiting one (the newest packet wins; the replaced one is counted). A
// device that vanishes (unplugged USB, closed pty) is closed and reopened by its path with
// exponential back-off.
//
// Memory: SerialSender holds two packet buffers of kMaxPacket bytes (2 KiB); nothing is
// allocated after open().
#include <cstddef>
#include <cstdint>
#include <string>

namespace mocapi::hal {

class SerialPort {
public:
	SerialPort() = default;
	~SerialPort();
	SerialPort(const SerialPort &) = delete;
	SerialPort &operator=(const SerialPort &) = delete;

	// Opens `path` (O_NONBLOCK, no controlling tty), raw 8N1, no flow control, `baud`
	// bits/s: a standard rate (up to B4000000 where the C library has the constant), or any
	// other rate through termios2/BOTHER where the driver allows it. False with *err.
	[[nodiscard]] bool open(const std::string &path, uint32_t baud, std::string *err);
	void close();
	[[nodiscard]] bool isOpen() const { return fd_ >= 0; }
	[[nodiscard]] int fd() const { return fd_; }

	// Non-blocking; bytes transferred, or -errno (-EAGAIN when the driver's buffer is full
	// or nothing is there to read).
	[[nodiscard]] long write(const uint8_t *data, size_t n);
	[[nodiscard]] long read(uint8_t *data, size_t cap);
	// Waits up to timeoutMs for input (or hang-up). True when read() has something to say.
	[[nodiscard]] bool waitReadable(int timeoutMs);
	// The output rate the driver reports, bits/s (0 when unknown).
	[[nodiscard]] uint32_t baud() const;

private:
	int fd_ = -1;
};

// "DEV" or "DEV@BAUD" (e.g. /dev/ttyACM0@921600). False when BAUD is not a positive number.
[[nodiscard]] bool parseSerialSpec(const std::string &spec, uint32_t defaultBaud, std::string *path,
				   uint32_t *baud);

struct SerialStats {
	uint64_t packetsSent = 0;     // packets completely written
	uint64_t bytesWritten = 0;
	uint64_t dropSuperseded = 0;  // a waiting packet replaced by a newer one (line too slow)
	uint64_t dropNotOpen = 0;     // the device was absent (waiting to be reopened)
	uint64_t dropLost = 0;        // packets in flight or waiting when the device vanished
	uint64_t wouldBlock = 0;      // writes that found the driver's buffer full (EAGAIN)
	uint64_t deviceLost = 0;      // write errors that closed the device
	uint64_t reopens = 0;         // successful reopens after a loss
	uint64_t reopenFailures = 0;  // failed reopen attempts
	int lastErrno = 0;
};

class SerialSender {
public:
	static constexpr size_t kMaxPacket = 1024;
	static constexpr uint64_t kFirstBackoffNs = 100'000'000;  // 0.1 s, doubling
	static constexpr uint64_t kMaxBackoffNs = 5'000'000'000;  // to at most 5 s

	// Opens the device (which must exist now); later losses are recovered by reopening.
	[[nodiscard]] bool open(const std::string &path, uint32_t baud, std::string *err);

	// Queues one framed packet (n <= kMaxPacket; longer ones are dropped as superseded)
	// and writes what the driver takes now. nowNs: hal::monotonicNs(). Never blocks.
	void send(const uint8_t *packet, size_t n, uint64_t nowNs);
	// Writes pending bytes and retries a lost device when its back-off has expired.
	void service(uint64_t nowNs);
	// Waits (poll) up to timeoutNs for the pending packets to be written; true when done.
	[[nodiscard]] bool flush(uint64_t timeoutNs);

	[[nodiscard]] const SerialStats &stats() const { return stats_; }
	[[nodiscard]] bool isOpen() const { return port_.isOpen(); }
	[[nodiscard]] bool idle() const { return inflightLen_ == 0; }
	[[nodiscard]] uint32_t baud() const { return port_.baud(); }
	[[nodiscard]] int fd() const { return port_.fd(); }

private:
	void pump();
	void lose(int err, uint64_t nowNs);

	SerialPort port_;
	std::string path_;
	uint32_t baud_ = 0;
	uint8_t inflight_[kMaxPacket];
	size_t inflightLen_ = 0, inflightOff_ = 0;
	uint8_t waiting_[kMaxPacket];
	size_t waitingLen_ = 0;
	uint64_t retryAtNs_ = 0, backoffNs_ = kFirstBackoffNs;
	uint64_t lastNowNs_ = 0;
	SerialStats stats_;
};

} // namespace mocapi::hal
