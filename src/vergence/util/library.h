// Libraries loaded on first use. vergence keeps what only some commands need (Ceres,
// OpenCV's drawing and vision code) in its own shared libraries, which the analysis path
// (maps, bounds, margins, the fast servo loop) never loads: the `vergence` binary links the
// light modules only and asks for a heavy one when a command first needs it. A library is
// libvergence_<name>.so in the folder of libvergence_util.so (the build tree's lib/ or the
// installed lib folder); a program that already links it gets the same copy.
#pragma once

#include <string>

namespace vergence::util {

// The address of `symbol` in libvergence_<library>.so, loading it (once, thread-safe) when
// it is not loaded yet. Throws std::runtime_error naming the file and the loader's reason
// when the library or the symbol is missing (an installation fault: exit 1, not bad input).
void* LibrarySymbol(const std::string& library, const std::string& symbol);

// LibrarySymbol cast to the function type F, which must be the type the library defines.
template <class F>
F* LibraryFunction(const std::string& library, const std::string& symbol) {
  return reinterpret_cast<F*>(LibrarySymbol(library, symbol));
}

// The folder the vergence libraries are loaded from.
std::string LibraryFolder();

}  // namespace vergence::util
