#include "support/thread_allocs.hpp"

#include <cstdlib>
#include <new>

namespace {
thread_local long tAllocs = 0;
} // namespace

// The replacements below pair malloc with free; GCC cannot see that once it inlines them.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void *operator new(std::size_t n)
{
	++tAllocs;
	if (void *p = std::malloc(n ? n : 1))
		return p;
	throw std::bad_alloc();
}
void operator delete(void *p) noexcept
{
	std::free(p);
}
void operator delete(void *p, std::size_t) noexcept
{
	std::free(p);
}

namespace mocapi::test {

long threadAllocations()
{
	return tAllocs;
}

} // namespace mocapi::test
