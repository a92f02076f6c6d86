#pragma once
// A small OSC 1.0 encoder (opensoundcontrol.org spec 1.0): messages with int32 `i`, float32
// `f` and string `s` arguments, and bundles of messages, written big-endian into a buffer
// the caller owns. Strings (address, type tags, `s` arguments) end in a NUL and are padded
// with NULs to a multiple of 4 bytes; a bundle is "#bundle\0", a 64-bit NTP time tag, then
// each element as an int32 byte count followed by the element.
//
// Memory: none allocated; a write that does not fit sets overflow() and writes nothing more.
#include <cstddef>
#include <cstdint>

namespace mocapi::wire {

inline constexpr uint64_t kOscImmediately = 1; // the time tag "process at once"

class OscWriter {
public:
	OscWriter(uint8_t *buf, size_t cap) : buf_(buf), cap_(cap) {}

	void beginBundle(uint64_t timeTag = kOscImmediately);
	// A message (inside the bundle when one was begun): address, then the type tags of the
	// arguments without the leading ',' (e.g. "sfffffff"); then one add*() per tag in order.
	void beginMessage(const char *address, const char *types);
	void addInt(int32_t v);
	void addFloat(float v);
	void addString(const char *s);
	void endMessage();

	[[nodiscard]] size_t size() const { return n_; }
	[[nodiscard]] bool overflow() const { return overflow_; }
	[[nodiscard]] const uint8_t *data() const { return buf_; }

private:
	void put(const void *p, size_t n);
	void putU32(uint32_t v);
	void putString(const char *s, const char *prefix = "");

	uint8_t *buf_;
	size_t cap_;
	size_t n_ = 0;
	bool overflow_ = false;
	bool inBundle_ = false;
	size_t sizeAt_ = 0; // where the current bundle element's byte count goes
};

} // namespace mocapi::wire
