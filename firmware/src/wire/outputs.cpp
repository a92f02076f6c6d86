#include "wire/outputs.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstring>

namespace mocapi::wire {

PoseOutputs::~PoseOutputs()
{
	if (capture_)
		std::fclose(capture_);
}

bool PoseOutputs::open(const OutputOptions &opt, std::string *err)
{
	if (!opt.serial.empty()) {
		uint32_t baud = 0;
		if (!hal::parseSerialSpec(opt.serial, kDefaultBaud, &serialPath_, &baud)) {
			*err = "--serial: '" + opt.serial + "' is not DEV or DEV@BAUD";
			return false;
		}
		if (!serial_.open(serialPath_, baud, err)) {
			*err = "--serial: " + *err;
			return false;
		}
		serialOn_ = true;
	}
	if (!opt.udp.empty()) {
		hal::UdpSenderOptions u;
		u.bindAddress = opt.udpBind;
		if (!udp_.open(opt.udp, u, err)) {
			*err = "--udp: " + *err;
			return false;
		}
		udpDest_ = opt.udp;
		udpOn_ = true;
	}
	if (!opt.vmc.empty()) {
		if (!vmc_.open(opt.vmc, hal::UdpSenderOptions{}, err)) {
			*err = "--vmc: " + *err;
			return false;
		}
		vmcDest_ = opt.vmc;
		vmcBody_ = opt.vmcBody;
		vmcOn_ = true;
	}
	if (!opt.capturePath.empty()) {
		const std::string &file = opt.captureFile.empty() ? opt.capturePath : opt.captureFile;
		capture_ = std::fopen(file.c_str(), "wb");
		if (!capture_) {
			*err = "--capture: " + opt.capturePath + ": " + std::strerror(errno);
			return false;
		}
		capturePath_ = opt.capturePath;
	}
	return true;
}

bool PoseOutputs::sendPose(const dsp::PoseFrame &pose, uint16_t flags, uint64_t nowNs)
{
	const size_t n = encoder_.encode(pose, flags, raw_);
	if (udpOn_)
		(void)udp_.send(raw_, n);
	if (vmcOn_) {
		const size_t b = encodeVmcBundle(pose, vmcBody_, vmcBundle_, sizeof(vmcBundle_));
		if (b)
			(void)vmc_.send(vmcBundle_, b);
	}
	if (!serialOn_ && !capture_)
		return true;
	const size_t f = cobsFrame(raw_, n, framed_, sizeof(framed_));
	if (serialOn_)
		serial_.send(framed_, f, nowNs);
	if (capture_ && std::fwrite(framed_, 1, f, capture_) != f)
		captureFailed_ = true;
	return !captureFailed_;
}

bool PoseOutputs::finish(uint64_t timeoutNs, std::string *err)
{
	if (serialOn_)
		(void)serial_.flush(timeoutNs);
	if (capture_) {
		const bool ok = std::fflush(capture_) == 0 && !std::ferror(capture_) && !captureFailed_;
		const bool closed = std::fclose(capture_) == 0;
		capture_ = nullptr;
		if (!ok || !closed) {
			*err = "--capture: " + capturePath_ + ": write failed: " + std::strerror(errno);
			return false;
		}
	}
	return true;
}

std::string PoseOutputs::summary() const
{
	std::string s;
	char line[512];
	if (udpOn_) {
		const hal::UdpStats &u = udp_.stats();
		std::snprintf(line, sizeof(line),
			      "udp %s: %" PRIu64 " packets sent, dropped %" PRIu64
			      " (socket busy %" PRIu64 ", refused %" PRIu64 ", error %" PRIu64 ")\n",
			      udpDest_.c_str(), u.sent, u.dropBusy + u.dropRefused + u.dropError,
			      u.dropBusy, u.dropRefused, u.dropError);
		s += line;
	}
	if (vmcOn_) {
		const hal::UdpStats &u = vmc_.stats();
		std::snprintf(line, sizeof(line),
			      "vmc %s: %" PRIu64 " bundles sent, dropped %" PRIu64 "\n", vmcDest_.c_str(), u.sent,
			      u.dropBusy + u.dropRefused + u.dropError);
		s += line;
	}
	if (serialOn_) {
		const hal::SerialStats &t = serial_.stats();
		std::snprintf(line, sizeof(line),
			      "serial %s: %" PRIu64 " packets sent, dropped %" PRIu64
			      " (line busy %" PRIu64 ", device absent %" PRIu64 ", device lost %" PRIu64
			      "); %" PRIu64 " reopens\n",
			      serialPath_.c_str(), t.packetsSent,
			      t.dropSuperseded + t.dropNotOpen + t.dropLost, t.dropSuperseded,
			      t.dropNotOpen, t.dropLost, t.reopens);
		s += line;
	}
	if (!capturePath_.empty()) {
		std::snprintf(line, sizeof(line), "capture: %s (%" PRIu32 " packets)\n",
			      capturePath_.c_str(), encoder_.nextSeq());
		s += line;
	}
	return s;
}

} // namespace mocapi::wire
