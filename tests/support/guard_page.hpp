#pragma once
// A readable page followed by an unreadable one, for tests that a kernel reads nothing past
// the end of its row: place the row so that its last byte is end() - 1, and a read beyond it
// faults. Linux (mmap, mprotect); base is null when the pages could not be made.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>

namespace mocapi::test {

class GuardedPage {
public:
	GuardedPage() : page_(size_t(::sysconf(_SC_PAGESIZE)))
	{
		void *m = ::mmap(nullptr, 2 * page_, PROT_READ | PROT_WRITE,
				 MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
		if (m == MAP_FAILED)
			return;
		base_ = static_cast<uint8_t *>(m);
		if (::mprotect(base_ + page_, page_, PROT_NONE) != 0) {
			::munmap(base_, 2 * page_);
			base_ = nullptr;
		}
	}
	~GuardedPage()
	{
		if (base_)
			::munmap(base_, 2 * page_);
	}
	GuardedPage(const GuardedPage &) = delete;
	GuardedPage &operator=(const GuardedPage &) = delete;

	uint8_t *base() const { return base_; }	       // first readable byte (null on failure)
	uint8_t *end() const { return base_ + page_; } // first unreadable byte
	size_t page() const { return page_; }

private:
	size_t page_;
	uint8_t *base_ = nullptr;
};

} // namespace mocapi::test
