// Extension points: functions a module needs from a library it must not link.
//
// vergence keeps what only some commands need (Ceres, OpenCV's drawing and vision code, yaml-cpp)
// in shared libraries of their own that the analysis path never maps (start-up is part of every
// command's cost). Such a library usually links the module that needs it (the renderer draws the
// report module's Plot), so the module cannot load it itself without a cycle that neither the
// includes nor CMake would show. Instead the module declares an Extension: a named slot that
// resolves the library's entry symbols through a resolver installed from above, by the layer that
// links both (plugins/plugins.h: the one place that loads libraries, with the table of which and
// why). The module names the library only for its messages; the edge is drawn in
// docs/architecture.md.
#pragma once

#include <atomic>
#include <string>

namespace vergence::util {

// Returns the address of `symbol` in the extension's library (loading it on first use), or
// throws std::runtime_error naming the file (an installation fault: exit 1).
using SymbolResolver = void* (*)(const char* library, const char* symbol);

class Extension {
 public:
  // `library`: the name of the library that provides the entry symbols (libvergence_<library>.so).
  explicit constexpr Extension(const char* library) : library_(library) {}
  Extension(const Extension&) = delete;
  Extension& operator=(const Extension&) = delete;

  // Installs the resolver (plugins::Install does, for every extension point).
  void Install(SymbolResolver resolver) { resolver_.store(resolver, std::memory_order_release); }
  bool installed() const { return resolver_.load(std::memory_order_acquire) != nullptr; }
  const char* library() const { return library_; }

  // The address of `symbol`; throws InternalError when no resolver was installed (a program
  // that uses the extension without plugins::Install: a bug, not bad input).
  void* Symbol(const char* symbol) const;

  // Symbol cast to the function type F, which must be the type the library defines.
  template <class F>
  F* Function(const char* symbol) const {
    return reinterpret_cast<F*>(Symbol(symbol));
  }

 private:
  const char* library_;
  std::atomic<SymbolResolver> resolver_{nullptr};
};

}  // namespace vergence::util
