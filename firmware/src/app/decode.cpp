#include "app/decode.hpp"

#include <cerrno>
#include <cinttypes>
#include <csignal>
#include <cstring>

#include "dsp/pose.hpp"
#include "io/output_guard.hpp"
#include "hal/clock.hpp"
#include "hal/files.hpp"
#include "hal/serial.hpp"
#include "hal/udp.hpp"
#include "mocapi/packet.h"
#include "take/poses_csv.hpp"
#include "wire/outputs.hpp"
#include "wire/pose_packet.hpp"

namespace mocapi::fw {

namespace {

volatile std::sig_atomic_t gStop = 0;

extern "C" void onStopSignal(int)
{
	gStop = 1;
}

void appendInt(std::string *s, int64_t v)
{
	appendFixed(s, v, 0, 0);
}

class Decoder {
public:
	Decoder(std::FILE *out, DecodeStats *st, bool flushRows) : out_(out), st_(st), flush_(flushRows)
	{
		mc_deframer_init(&d_);
		row_.reserve(512);
	}

	void pushBytes(const uint8_t *p, size_t n)
	{
		for (size_t i = 0; i < n; ++i) {
			const int r = mc_deframer_push(&d_, p[i]);
			if (r == MC_FRAME)
				packet(d_.buf, d_.len);
			else if (r < 0)
				st_->malformed++;
		}
	}

	void packet(const uint8_t *p, size_t n)
	{
		mc_pose pose;
		switch (mc_parse(p, n, &pose)) {
		case MC_OK:
			break;
		case MC_ERR_CRC:
			st_->crcErrors++;
			return;
		case MC_ERR_TYPE:
			st_->unknownTypes++;
			return;
		case MC_ERR_VERSION:
			st_->unknownVersions++;
			return;
		default:
			st_->malformed++;
			return;
		}
		if (havePrev_) {
			const uint32_t step = pose.seq - prevSeq_;
			if (step == 0 || step > 0x80000000u) {
				st_->outOfOrder++;
			} else if (step > 1) {
				st_->gaps++;
				st_->missing += step - 1;
			}
		}
		havePrev_ = true;
		prevSeq_ = pose.seq;
		st_->packets++;
		printRow(pose);
	}

	[[nodiscard]] bool failed() const { return std::ferror(out_) != 0; }

private:
	void printRow(const mc_pose &p)
	{
		// Entries by id; absent ones print as missing.
		const mc_marker *mk[MC_MARKERS] = {};
		const mc_joint *jt[MC_JOINTS] = {};
		for (unsigned i = 0; i < p.marker_count; ++i)
			mk[p.markers[i].id] = &p.markers[i];
		for (unsigned i = 0; i < p.joint_count; ++i)
			jt[p.joints[i].id] = &p.joints[i];
		auto ok = [](uint8_t s) { return s == MC_STATE_MEASURED || s == MC_STATE_SINGLE_VIEW; };
		std::string &s = row_;
		s.clear();
		appendInt(&s, p.seq);
		s += ',';
		appendInt(&s, int64_t(p.t_us));
		char states[MC_MARKERS + MC_JOINTS + 1] = {};
		for (unsigned m = 0; m < MC_MARKERS; ++m) {
			const mc_marker z{};
			const mc_marker &e = mk[m] ? *mk[m] : z;
			for (int16_t v : {e.x, e.y, e.z}) {
				s += ',';
				appendInt(&s, v);
			}
			s += ok(e.state) ? ",1" : ",0";
			states[m] = char('0' + e.state);
		}
		for (unsigned k = 0; k < MC_JOINTS; ++k) {
			mc_joint z{};
			z.w = MC_Q14_ONE;
			const mc_joint &e = jt[k] ? *jt[k] : z;
			for (int16_t v : {e.w, e.x, e.y, e.z}) {
				s += ',';
				appendFixed(&s, v, 14, 6);
			}
			s += ok(e.state) ? ",1" : ",0";
			states[MC_MARKERS + k] = char('0' + e.state);
		}
		s += ',';
		appendInt(&s, p.seq);
		s += ',';
		s += states;
		s += '\n';
		std::fwrite(s.data(), 1, s.size(), out_);
		if (flush_)
			std::fflush(out_);
	}

	std::FILE *out_;
	DecodeStats *st_;
	bool flush_;
	mc_deframer d_;
	bool havePrev_ = false;
	uint32_t prevSeq_ = 0;
	std::string row_;
};

} // namespace

std::string decodeCsvHeader()
{
	// The poses CSV's columns without the M_err ones (v1 packets carry no error estimate).
	const std::string poses = posesCsvHeader();
	std::string h;
	size_t start = 0;
	while (start < poses.size()) {
		size_t end = poses.find_first_of(",\n", start);
		const std::string name = poses.substr(start, end - start);
		if (name.size() < 4 || name.compare(name.size() - 4, 4, "_err") != 0) {
			h += name;
			h += ',';
		}
		start = end + 1;
	}
	return h + "seq,state\n";
}

int runDecode(const DecodeOptions &opt, std::FILE *out, std::FILE *log, DecodeStats *stats,
	      std::string *err)
{
	const int sources = !opt.serial.empty() + !opt.udp.empty() + !opt.file.empty();
	if (sources != 1) {
		*err = "decode: give exactly one of --serial DEV[@BAUD], --udp PORT, FILE";
		return 2;
	}
	*stats = {};
	std::FILE *capture = nullptr;
	if (!opt.capturePath.empty()) {
		// The capture grows as packets arrive (a live stream ends by a signal), so it is
		// written in place, but never over the input or anything but a regular file.
		RunOutputs guard;
		if (!opt.file.empty())
			guard.protect(opt.file);
		const hal::FileInfo info = hal::fileInfo(opt.capturePath);
		if (guard.isInput(opt.capturePath)) {
			*err = "--capture: " + opt.capturePath + " is the input of this run; name a new file";
			return 1;
		}
		if (info.kind != hal::FileKind::kMissing && info.kind != hal::FileKind::kRegular) {
			*err = "--capture: " + opt.capturePath + " is a " + hal::kindName(info.kind) +
			       ", not a regular file";
			return 1;
		}
		capture = std::fopen(opt.capturePath.c_str(), "wb");
		if (!capture) {
			*err = "--capture: " + opt.capturePath + ": " + std::strerror(errno);
			return 1;
		}
	}
	const bool live = opt.file.empty();
	Decoder dec(out, stats, live);
	std::fputs(decodeCsvHeader().c_str(), out);
	if (live)
		std::fflush(out);
	bool captureFailed = false;
	auto save = [&](const uint8_t *p, size_t n) {
		if (capture && std::fwrite(p, 1, n, capture) != n)
			captureFailed = true;
	};
	auto done = [&] { return gStop || (opt.count && stats->packets >= opt.count); };
	uint8_t buf[65536];
	int rc = 0;

	if (!opt.file.empty()) {
		std::FILE *f = std::fopen(opt.file.c_str(), "rb");
		if (!f) {
			*err = opt.file + ": " + std::strerror(errno);
			rc = 1;
		} else {
			size_t n;
			while (!done() && (n = std::fread(buf, 1, sizeof(buf), f)) > 0) {
				save(buf, n);
				dec.pushBytes(buf, n);
			}
			if (std::ferror(f)) {
				*err = opt.file + ": read failed";
				rc = 1;
			}
			std::fclose(f);
		}
	} else {
		gStop = 0;
		std::signal(SIGINT, onStopSignal);
		std::signal(SIGTERM, onStopSignal);
		hal::SerialPort port;
		hal::UdpReceiver udp;
		if (!opt.serial.empty()) {
			std::string path;
			uint32_t baud = 0;
			if (!hal::parseSerialSpec(opt.serial, wire::kDefaultBaud, &path, &baud)) {
				*err = "--serial: '" + opt.serial + "' is not DEV or DEV@BAUD";
				rc = 2;
			} else if (!port.open(path, baud, err)) {
				*err = "--serial: " + *err;
				rc = 1;
			} else {
				std::fprintf(log, "decode: reading %s at %" PRIu32 " baud\n", path.c_str(), baud);
			}
		} else if (!udp.open(opt.udp, err)) {
			*err = "--udp: " + *err;
			rc = 1;
		} else {
			std::fprintf(log, "decode: listening on udp port %u\n", unsigned(udp.port()));
		}
		std::fflush(log);
		uint64_t lastNs = hal::monotonicNs();
		const uint64_t idleNs = uint64_t(opt.idleSeconds * 1e9);
		while (rc == 0 && !done()) {
			long n = 0;
			if (port.isOpen()) {
				if (port.waitReadable(200)) {
					n = port.read(buf, sizeof(buf));
					if (n == -EAGAIN)
						n = 0;
				}
			} else {
				n = udp.receive(buf, sizeof(buf), 200);
			}
			if (n < 0) {
				*err = std::string("decode: ") + std::strerror(int(-n));
				rc = 1;
				break;
			}
			const uint64_t now = hal::monotonicNs();
			if (n == 0) {
				if (idleNs && now - lastNs >= idleNs)
					break;
				continue;
			}
			lastNs = now;
			if (port.isOpen()) {
				save(buf, size_t(n));
				dec.pushBytes(buf, size_t(n));
			} else {
				uint8_t framed[wire::framedCapacity(sizeof(buf))];
				const size_t f = wire::cobsFrame(buf, size_t(n), framed, sizeof(framed));
				save(framed, f);
				dec.packet(buf, size_t(n));
			}
		}
		std::signal(SIGINT, SIG_DFL);
		std::signal(SIGTERM, SIG_DFL);
	}
	if (capture && (std::fclose(capture) != 0 || captureFailed) && rc == 0) {
		*err = "--capture: " + opt.capturePath + ": write failed";
		rc = 1;
	}
	std::fflush(out);
	if (dec.failed() && rc == 0) {
		*err = "decode: writing the CSV failed";
		rc = 1;
	}
	std::fprintf(log,
		     "decode: %" PRIu64 " packets, %" PRIu64 " CRC errors, %" PRIu64 " gaps (%" PRIu64
		     " missing), %" PRIu64 " out of order, %" PRIu64 " unknown types, %" PRIu64
		     " unknown versions, %" PRIu64 " malformed\n",
		     stats->packets, stats->crcErrors, stats->gaps, stats->missing, stats->outOfOrder,
		     stats->unknownTypes, stats->unknownVersions, stats->malformed);
	return rc;
}

} // namespace mocapi::fw
