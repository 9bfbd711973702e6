// The test binary's global operator new, counted on the threads that ask for it (counting_new.cpp),
// so a test can prove a build made no allocation outside the resources it was given.
#pragma once

#include <cstddef>

namespace probekit::test {

// Counting on this thread starts from zero.
void start_counting_new();
// Calls of global operator new on this thread since start_counting_new(); stops counting.
std::size_t stop_counting_new();

}  // namespace probekit::test
