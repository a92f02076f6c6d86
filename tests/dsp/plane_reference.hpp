#pragma once
// What the labelling tests share (test_label.cpp, test_detect.cpp, the rim tests): a bit plane
// with garbage in its padding words (the code under test must never read them) and the slow
// obvious 8-connected flood fill the labeller is checked against.
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "dsp/bitplane.hpp"

namespace mocapi::dsp::plane_ref {

struct Plane {
	std::vector<uint64_t> store;
	BitPlane p;
	Plane(int32_t w, int32_t h, int32_t padWords = 1)
	{
		p.width = w;
		p.height = h;
		p.strideWords = wordsPerRow(w) + padWords;
		store.assign(size_t(p.strideWords) * size_t(h), 0);
		p.words = store.data();
		for (int32_t y = 0; y < h; y++)
			for (int32_t i = wordsPerRow(w); i < p.strideWords; i++)
				p.row(y)[i] = ~uint64_t{0};
	}
	void set(int32_t x, int32_t y, bool v = true) { p.set(x, y, v); }
	bool get(int32_t x, int32_t y) const { return p.get(x, y); }
};

struct Comp {
	uint32_t area = 0;
	uint64_t sumX = 0, sumY = 0;
	int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
	uint32_t order = 0;  // raster index of the first pixel
};

// Flood fill, 8-connected, components in raster order of their first pixel.
inline std::vector<Comp> floodFill(const BitPlane &p)
{
	std::vector<int32_t> mark(size_t(p.width) * size_t(p.height), -1);
	std::vector<Comp> comps;
	std::vector<std::pair<int32_t, int32_t>> stack;
	for (int32_t y = 0; y < p.height; y++) {
		for (int32_t x = 0; x < p.width; x++) {
			if (!p.get(x, y) || mark[size_t(y) * size_t(p.width) + size_t(x)] >= 0)
				continue;
			Comp c;
			c.x0 = c.x1 = x;
			c.y0 = c.y1 = y;
			c.order = uint32_t(y * p.width + x);
			const int32_t id = int32_t(comps.size());
			stack.push_back({x, y});
			mark[size_t(y) * size_t(p.width) + size_t(x)] = id;
			while (!stack.empty()) {
				auto [cx, cy] = stack.back();
				stack.pop_back();
				c.area++;
				c.sumX += uint64_t(cx);
				c.sumY += uint64_t(cy);
				c.x0 = std::min(c.x0, cx);
				c.x1 = std::max(c.x1, cx);
				c.y0 = std::min(c.y0, cy);
				c.y1 = std::max(c.y1, cy);
				for (int32_t dy = -1; dy <= 1; dy++)
					for (int32_t dx = -1; dx <= 1; dx++) {
						const int32_t nx = cx + dx, ny = cy + dy;
						if (nx < 0 || ny < 0 || nx >= p.width || ny >= p.height)
							continue;
						int32_t &m = mark[size_t(ny) * size_t(p.width) + size_t(nx)];
						if (m >= 0 || !p.get(nx, ny))
							continue;
						m = id;
						stack.push_back({nx, ny});
					}
			}
			comps.push_back(c);
		}
	}
	return comps;
}

} // namespace mocapi::dsp::plane_ref
