// The libraries vergence loads on first use instead of linking, in one table with the reason,
// and the one place that loads them.
//
// A module that needs such a library declares an extension point (util/extension.h) and never
// loads it itself: the libraries below link the module that needs them, so the module loading
// them would be a cycle. plugins links the modules whose extension points it fills, and loads
// the libraries (dlopen of libvergence_<name>.so beside libvergence_plugins.so, once, RTLD_GLOBAL
// so that a program that links one gets the same copy). The edges are drawn in
// docs/architecture.md ("What a command loads"):
//
//   module (extension point)            library it resolves   which links the module
//   report (report::RenderExtension)     render                report, imaging
//   sim (sim::ImageFrontExtension)       sim_images            sim, imaging
//   cli (cli::CalibrationCommands)       cli_calibration       cli, calibration, paper, ...
//   plugins::ReadRig (this module)       interop               io
#pragma once

#include <string>
#include <vector>

namespace vergence::plugins {

struct PluginLibrary {
  const char* name;    // libvergence_<name>.so
  const char* brings;  // what it maps that the rest does not need
  const char* loaded;  // when a command loads it
};

// Every library vergence loads on first use.
const std::vector<PluginLibrary>& Libraries();

// Installs the resolvers of the library modules' extension points (report's renderer, sim's
// image front); a program calls it once before it draws a figure or runs the servo loop in image
// mode (the vergence binary, the Python module and the test fixtures do). Loads nothing.
void Install();

// The address of `symbol` in libvergence_<library>.so, loading the library (once, thread-safe)
// when it is not loaded yet. `library` must be in Libraries() (InternalError otherwise). Throws
// std::runtime_error naming the file and the loader's reason when the library or the symbol is
// missing (an installation fault: exit 1, not bad input). A util::SymbolResolver.
void* LibrarySymbol(const char* library, const char* symbol);

template <class F>
F* LibraryFunction(const char* library, const char* symbol) {
  return reinterpret_cast<F*>(LibrarySymbol(library, symbol));
}

// The folder the vergence libraries are loaded from.
std::string LibraryFolder();

}  // namespace vergence::plugins
