#include "take/poses_csv.hpp"

#include <cerrno>
#include <cstring>

#include "dsp/fixed.hpp"

namespace mocapi::fw {

void appendFixed(std::string *s, int64_t value, int fracBits, int decimals)
{
	int64_t pow10 = 1;
	for (int i = 0; i < decimals; ++i)
		pow10 *= 10;
	// Integer and fraction parts separately, so nothing wider than 64 bits is needed
	// (32-bit ARM has no __int128): rem < 2^fracBits <= 2^32 and pow10 <= 10^9 < 2^30.
	const bool neg = value < 0;
	const uint64_t mag = neg ? uint64_t(0) - uint64_t(value) : uint64_t(value);
	const uint64_t mask = fracBits > 0 ? (uint64_t(1) << fracBits) - 1 : 0;
	uint64_t ip = mag >> fracBits;
	uint64_t fp = fracBits > 0 ? ((mag & mask) * uint64_t(pow10) + (uint64_t(1) << (fracBits - 1))) >> fracBits
				   : 0;
	if (fp == uint64_t(pow10)) {  // rounded up into the next integer
		fp = 0;
		++ip;
	}
	const bool zero = ip == 0 && fp == 0;
	char buf[48];
	int n = 0;
	if (neg && !zero)
		buf[n++] = '-';
	char tmp[24];
	int t = 0;
	uint64_t x = ip;
	do {
		tmp[t++] = char('0' + x % 10);
		x /= 10;
	} while (x);
	while (t)
		buf[n++] = tmp[--t];
	if (decimals > 0) {
		buf[n++] = '.';
		uint64_t f = fp;
		for (int i = decimals - 1; i >= 0; --i) {
			buf[n + i] = char('0' + f % 10);
			f /= 10;
		}
		n += decimals;
	}
	s->append(buf, size_t(n));
}

namespace {

void appendUint(std::string *s, uint64_t v)
{
	char tmp[24];
	int t = 0;
	do {
		tmp[t++] = char('0' + v % 10);
		v /= 10;
	} while (v);
	while (t)
		s->push_back(tmp[--t]);
}

} // namespace

std::string posesCsvHeader()
{
	std::string h = "frame,t_us";
	for (const char *m : dsp::kMarkerNames)
		for (const char *c : {"_x", "_y", "_z", "_ok", "_err"})
			h += std::string(",") + m + c;
	for (const char *j : dsp::kJointNames)
		for (const char *c : {"_w", "_x", "_y", "_z", "_ok"})
			h += std::string(",") + j + c;
	h += '\n';
	return h;
}

bool jointSeenThisFrame(const dsp::PoseFrame &p, int k)
{
	// Joint k of arm k / 2 turns the bone from that arm's marker of colour k % 2 to the next one.
	const int a = dsp::markerOf(k / 2, k % 2);
	return p.joints[k].status >= dsp::TrackStatus::kSingleView &&
	       dsp::seenThisFrame(p.markers[a]) && dsp::seenThisFrame(p.markers[a + 1]);
}

void appendPosesCsvRow(std::string *s, const dsp::PoseFrame &p)
{
	appendUint(s, p.frame);
	s->push_back(',');
	appendUint(s, p.tUs);
	for (const dsp::MarkerEstimate &m : p.markers) {
		for (int32_t v : {m.posMmQ16.x, m.posMmQ16.y, m.posMmQ16.z}) {
			s->push_back(',');
			appendFixed(s, v, dsp::kQ16, 2);
		}
		s->append(dsp::seenThisFrame(m) ? ",1" : ",0");
		s->push_back(',');
		if (m.status == dsp::TrackStatus::kMissing)
			s->append("-1");
		else
			appendFixed(s, m.errMmQ16, dsp::kQ16, 2);
	}
	for (int k = 0; k < dsp::kNumJoints; ++k) {
		const dsp::JointEstimate &j = p.joints[k];
		for (int32_t v : {j.q.w, j.q.x, j.q.y, j.q.z}) {
			s->push_back(',');
			appendFixed(s, v, dsp::kQ30, 6);
		}
		s->append(jointSeenThisFrame(p, k) ? ",1" : ",0");
	}
	s->push_back('\n');
}

AtomicFile::~AtomicFile()
{
	abandon();
}

bool AtomicFile::open(const std::string &path, std::string *err)
{
	abandon();
	path_ = path;
	tmp_ = path + ".tmp";
	file_ = std::fopen(tmp_.c_str(), "wb");
	if (!file_) {
		*err = tmp_ + ": cannot create: " + std::strerror(errno);
		return false;
	}
	return true;
}

bool AtomicFile::write(const std::string &data, std::string *err)
{
	if (!file_ || std::fwrite(data.data(), 1, data.size(), file_) != data.size()) {
		*err = tmp_ + ": write failed: " + std::strerror(errno);
		return false;
	}
	return true;
}

bool AtomicFile::commit(std::string *err)
{
	if (!file_) {
		*err = path_ + ": not open";
		return false;
	}
	const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
	const bool closed = std::fclose(file_) == 0;
	file_ = nullptr;
	if (!ok || !closed) {
		*err = tmp_ + ": write failed: " + std::strerror(errno);
		std::remove(tmp_.c_str());
		return false;
	}
	if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
		*err = path_ + ": cannot rename from " + tmp_ + ": " + std::strerror(errno);
		std::remove(tmp_.c_str());
		return false;
	}
	return true;
}

void AtomicFile::abandon()
{
	if (file_) {
		std::fclose(file_);
		file_ = nullptr;
		std::remove(tmp_.c_str());
	}
}

} // namespace mocapi::fw
