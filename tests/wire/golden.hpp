#pragma once
// The fixed PoseFrame of firmware/PROTOCOL.md's worked example, and the hex blocks of that
// document (the test compares the encoder's bytes with the document's).
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dsp/pose.hpp"

namespace mocapi::test {

// seq 7, flags 0x0007, every state and a negative coordinate, a rounding half case and a
// zero byte inside the packet (r_hand missing at the origin).
inline constexpr uint32_t kGoldenSeq = 7;
inline constexpr uint16_t kGoldenFlags = 0x0007;

inline dsp::PoseFrame goldenPoseFrame()
{
	dsp::PoseFrame p;
	p.frame = 42;
	p.tUs = 1234567;
	auto mk = [](int32_t x, int32_t y, int32_t z, dsp::TrackStatus s, bool fromTrack) {
		dsp::MarkerEstimate m;
		m.posMmQ16 = {x, y, z};
		m.status = s;
		m.depthFromTrack = fromTrack;
		return m;
	};
	using S = dsp::TrackStatus;
	// mm in q15_16: -150.25 -> -9846784, 1300.5 -> 85229568 (rounds to 1301), ...
	p.markers[0] = mk(-9846784, 85229568, 131072000, S::kMeasured, false);  // -150.25 1300.5 2000
	p.markers[1] = mk(-24949555, 68825907, 131754885, S::kSingleView, false); // -380.7 1050.2 2010.42
	p.markers[2] = mk(-26214400, 52428800, 124518400, S::kSingleView, true); // -400 800 1900
	p.markers[3] = mk(9830400, 85196800, 131072000, S::kMeasured, false);    // 150 1300 2000
	p.markers[4] = mk(25591808, 68812800, 131072000, S::kMeasured, false);   // 390.5 1050 2000
	p.markers[5] = mk(0, 0, 0, S::kMissing, false);
	// 45 degrees about z: w = cos 22.5, z = sin 22.5 in q1_30.
	p.joints[0].q = {992008094, 0, 0, 410903207};
	p.joints[0].status = S::kMeasured;
	p.joints[1].q = {1073741824 - 1, -3000000, 12345678, -98765432};
	p.joints[1].status = S::kSingleView; // its l_hand is predicted: state 3
	p.joints[2].q = {759250125, 759250125, 0, 0}; // 90 degrees about x
	p.joints[2].status = S::kMeasured;
	p.joints[3].status = S::kMissing;
	return p;
}

// The bytes of the fenced block that follows the line `<!-- golden:NAME -->` in PROTOCOL.md.
inline std::vector<uint8_t> protocolDocHex(const std::string &path, const std::string &name)
{
	std::ifstream in(path);
	std::string line;
	const std::string tag = "<!-- golden:" + name + " -->";
	while (std::getline(in, line) && line.find(tag) == std::string::npos) {
	}
	std::vector<uint8_t> out;
	bool inBlock = false;
	while (std::getline(in, line)) {
		if (line.rfind("```", 0) == 0) {
			if (inBlock)
				break;
			inBlock = true;
			continue;
		}
		if (!inBlock)
			continue;
		std::istringstream words(line);
		std::string w;
		while (words >> w)
			out.push_back(uint8_t(std::stoul(w, nullptr, 16)));
	}
	return out;
}

} // namespace mocapi::test
