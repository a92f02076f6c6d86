// First pass of classifyRowsFast, portable: one candidate-bitmap test per chroma pair
// (candidates.hpp).
#include "dsp/candidates.hpp"

namespace mocapi::dsp {

namespace {

// The step as a constant so the loads are plain pointer increments.
template <int32_t kStep>
int32_t scan(const uint8_t *u, const uint8_t *v, int32_t n, const ChromaClassMap &map, uint16_t *out) {
	int32_t k = 0;
	for (int32_t i = 0; i < n; ++i) {
		// Branch-free append: the slot is written always and kept only for a candidate.
		out[k] = static_cast<uint16_t>(i);
		k += isCandidate(map, u[i * kStep], v[i * kStep]) ? 1 : 0;
	}
	return k;
}

} // namespace

int32_t candidatePairsPortable(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			       const ChromaClassMap &map, uint16_t *out) {
	switch (step) {
	case 1:
		return scan<1>(u, v, n, map, out);
	case 2:
		return scan<2>(u, v, n, map, out);
	default:
		return scan<4>(u, v, n, map, out);
	}
}

} // namespace mocapi::dsp
