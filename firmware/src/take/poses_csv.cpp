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
	// |value| < 2^63 / 10^9 for every field we print (q15_16 and q1_30 in int32).
	const __int128 num = __int128(value) * pow10;
	const __int128 den = __int128(1) << fracBits;
	const bool neg = num < 0;
	const __int128 mag = ((neg ? -num : num) + den / 2) / den;
	const uint64_t m = uint64_t(mag);
	char buf[48];
	int n = 0;
	const uint64_t ip = m / uint64_t(pow10), fp = m % uint64_t(pow10);
	if (neg && m != 0)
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
		for (const char *c : {"_x", "_y", "_z", "_ok"})
			h += std::string(",") + m + c;
	for (const char *j : dsp::kJointNames)
		for (const char *c : {"_w", "_x", "_y", "_z", "_ok"})
			h += std::string(",") + j + c;
	h += '\n';
	return h;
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
		s->append(m.status == dsp::TrackStatus::kMeasured ? ",1" : ",0");
	}
	for (const dsp::JointEstimate &j : p.joints) {
		for (int32_t v : {j.q.w, j.q.x, j.q.y, j.q.z}) {
			s->push_back(',');
			appendFixed(s, v, dsp::kQ30, 6);
		}
		s->append(j.status == dsp::TrackStatus::kMeasured ? ",1" : ",0");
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
