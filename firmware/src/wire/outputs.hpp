#pragma once
// Where pose packets go: a serial line (COBS-framed, hal::SerialSender), a UDP destination
// (one raw packet per datagram, hal::UdpSender), a capture file (the serial byte stream),
// a VMC receiver (one OSC bundle per frame over UDP, wire/vmc.hpp), any combination. Used by `mocapi replay` and, later, the live command.
//
// open() allocates (paths, sockets, the capture file's stdio buffer on its first write);
// sendPose() allocates nothing: the packet and its framing live in fixed members.
#include <cstdint>
#include <cstdio>
#include <string>

#include "dsp/pose.hpp"
#include "hal/serial.hpp"
#include "hal/udp.hpp"
#include "wire/pose_packet.hpp"
#include "wire/vmc.hpp"

namespace mocapi::wire {

struct OutputOptions {
	std::string serial;      // "DEV" or "DEV@BAUD" ("" = none)
	std::string udp;         // "HOST:PORT" ("" = none)
	std::string udpBind;     // source address for udp ("" = any)
	std::string capturePath; // write the serial byte stream of every packet ("" = none)
	std::string captureFile; // where the bytes go when not capturePath itself (a temporary
				 // renamed over capturePath later, io/output_guard.hpp); messages name capturePath
	std::string vmc;         // "HOST:PORT" of a VMC receiver ("" = none)
	VmcBody vmcBody;         // the take's [body] for the VMC axes and rest direction
};

inline constexpr uint32_t kDefaultBaud = 921600;

class PoseOutputs {
public:
	PoseOutputs() = default;
	~PoseOutputs();
	PoseOutputs(const PoseOutputs &) = delete;
	PoseOutputs &operator=(const PoseOutputs &) = delete;

	[[nodiscard]] bool open(const OutputOptions &opt, std::string *err);
	// A serial or UDP destination (not counting the capture file).
	[[nodiscard]] bool sends() const { return serialOn_ || udpOn_ || vmcOn_; }
	[[nodiscard]] bool any() const { return sends() || capture_; }

	// Encodes `pose` as the next packet (seq + 1) and hands it to every output. nowNs:
	// hal::monotonicNs(), for the serial line's reopen back-off. False only when the
	// capture file cannot be written.
	[[nodiscard]] bool sendPose(const dsp::PoseFrame &pose, uint16_t flags, uint64_t nowNs);
	// Writes pending serial bytes and retries a lost serial device (the live main loop calls
	// this between packets; never blocks, allocates nothing).
	void service(uint64_t nowNs)
	{
		if (serialOn_)
			serial_.service(nowNs);
	}
	// Writes what the serial line still holds (up to timeoutNs) and closes the capture
	// file. False with *err when the capture file failed.
	[[nodiscard]] bool finish(uint64_t timeoutNs, std::string *err);

	[[nodiscard]] uint32_t packets() const { return encoder_.nextSeq(); }
	// One line per output: packets sent and dropped by cause.
	[[nodiscard]] std::string summary() const;

private:
	PoseEncoder encoder_;
	uint8_t raw_[kPosePacketBytes] = {};
	uint8_t framed_[kFramedPoseBytes] = {};
	bool serialOn_ = false, udpOn_ = false, vmcOn_ = false;
	std::string serialPath_, udpDest_, capturePath_, vmcDest_;
	hal::SerialSender serial_;
	hal::UdpSender udp_;
	hal::UdpSender vmc_;
	VmcBody vmcBody_;
	uint8_t vmcBundle_[kVmcBundleMax] = {};
	std::FILE *capture_ = nullptr;
	bool captureFailed_ = false;
};

} // namespace mocapi::wire
