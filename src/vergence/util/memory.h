// How much memory the machine has, and a refusal of work that cannot fit in it: an input
// that asks for more (a grid of 200 000 x 200 000 points) is bad input (exit 2) with the
// size it would need, not a std::bad_alloc half-way through.
#pragma once

#include <cstdint>
#include <string>

namespace vergence::util {

// Physical memory of this machine in bytes (0 when the system does not say).
uint64_t PhysicalMemoryBytes();

// "2.4 TB", "512.0 MB".
std::string FormatBytes(double bytes);

// Throws InputError("WHAT needs about X of memory (COUNT x BYTES bytes); this machine has Y")
// when count * bytes_each exceeds the physical memory.
void RequireMemory(const std::string& what, double count, double bytes_each,
                   const std::string& advice);

}  // namespace vergence::util
