#pragma once
// Counts the operator new calls made on the calling thread, for tests that a loop allocates
// nothing while other threads (a library's own) may. A program that calls threadAllocations()
// links thread_allocs.cpp, which replaces the global operator new and delete (malloc and free
// underneath); the count is per thread, so it needs no synchronisation.
namespace mocapi::test {

// operator new calls on this thread since it started.
[[nodiscard]] long threadAllocations();

} // namespace mocapi::test
