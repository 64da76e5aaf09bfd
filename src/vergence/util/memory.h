// How much memory the machine has, and a refusal of work that cannot fit in it: an input
// that asks for more (a grid of 200 000 x 200 000 points) is bad input (exit 2) with the
// size it would need, not a std::bad_alloc half-way through.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vergence::util {

// Physical memory of this machine in bytes (0 when the system does not say).
uint64_t PhysicalMemoryBytes();

// "2.4 TB", "512.0 MB".
std::string FormatBytes(double bytes);

// Throws InputError("WHAT needs about X of memory (COUNT x BYTES bytes); this machine has Y")
// when count * bytes_each exceeds the physical memory.
void RequireMemory(const std::string& what, double count, double bytes_each,
                   const std::string& advice);

// Asks the system to back the whole pages of [data, data + bytes) with huge pages (Linux:
// madvise MADV_HUGEPAGE; elsewhere, or for less than one huge page, nothing). Advice only: the
// memory and its contents are unchanged, whatever the system answers.
void AdviseHugePages(const void* data, size_t bytes);

// v->assign(n, value) for a large column of a grid (a map's flags, its eigenvalues): the storage
// is allocated, advised to huge pages, then written. Written once, such a column costs less to
// compute than to fault in 4 KiB at a time (tens of thousands of page faults for a 16 M-point
// map, more than the map's whole computation on a virtual machine).
template <class T>
void AssignLarge(std::vector<T>* v, size_t n, const T& value) {
  v->clear();
  v->reserve(n);  // a fresh allocation: no page of it touched yet
  AdviseHugePages(v->data(), n * sizeof(T));
  v->assign(n, value);
}

}  // namespace vergence::util
