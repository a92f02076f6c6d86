#include "wire/osc.hpp"

#include <cstring>

namespace mocapi::wire {

void OscWriter::put(const void *p, size_t n)
{
	if (overflow_ || n > cap_ - n_) {
		overflow_ = true;
		return;
	}
	std::memcpy(buf_ + n_, p, n);
	n_ += n;
}

void OscWriter::putU32(uint32_t v)
{
	const uint8_t b[4] = {uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
	put(b, 4);
}

void OscWriter::putString(const char *s, const char *prefix)
{
	const size_t lp = std::strlen(prefix), ls = std::strlen(s);
	put(prefix, lp);
	put(s, ls);
	// One NUL at least, up to a multiple of 4.
	static const uint8_t zeros[4] = {};
	put(zeros, 4 - (lp + ls) % 4);
}

void OscWriter::beginBundle(uint64_t timeTag)
{
	put("#bundle", 8); // with its NUL: 8 bytes
	putU32(uint32_t(timeTag >> 32));
	putU32(uint32_t(timeTag));
	inBundle_ = true;
}

void OscWriter::beginMessage(const char *address, const char *types)
{
	if (inBundle_) {
		sizeAt_ = n_;
		putU32(0); // patched by endMessage
	}
	putString(address);
	putString(types, ",");
}

void OscWriter::addInt(int32_t v)
{
	putU32(uint32_t(v));
}

void OscWriter::addFloat(float v)
{
	uint32_t u;
	std::memcpy(&u, &v, 4);
	putU32(u);
}

void OscWriter::addString(const char *s)
{
	putString(s);
}

void OscWriter::endMessage()
{
	if (!inBundle_ || overflow_)
		return;
	const uint32_t len = uint32_t(n_ - sizeAt_ - 4);
	const uint8_t b[4] = {uint8_t(len >> 24), uint8_t(len >> 16), uint8_t(len >> 8), uint8_t(len)};
	std::memcpy(buf_ + sizeAt_, b, 4);
}

} // namespace mocapi::wire
