// Libraries loaded on use (plugins/plugins.h): found beside libvergence_plugins.so, loaded once,
// and a missing library or symbol is an error that names the file (an installation fault).
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "vergence/plugins/plugins.h"
#include "vergence/util/error.h"
#include "vergence/util/extension.h"

namespace vergence::plugins {
namespace {

TEST(Library, FolderIsTheOneOfTheUtilLibrary) {
  const std::filesystem::path folder = LibraryFolder();
  EXPECT_TRUE(std::filesystem::exists(folder / "libvergence_plugins.so")) << folder;
}

TEST(Library, LoadsALibraryOnFirstUseOnce) {
  const std::string path = LibraryFolder() + "/libvergence_render.so";
  // This test program does not link the renderer: it is not loaded until asked for.
  EXPECT_EQ(::dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD), nullptr);
  void* a = LibrarySymbol("render", "vergence_plot_png");
  ASSERT_NE(a, nullptr);
  void* loaded = ::dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  EXPECT_NE(loaded, nullptr);
  if (loaded) ::dlclose(loaded);
  EXPECT_EQ(LibrarySymbol("render", "vergence_plot_png"), a);
  EXPECT_EQ(::dlsym(RTLD_DEFAULT, "vergence_plot_png"), a);  // RTLD_GLOBAL: one copy
}

TEST(Library, MissingSymbolNamesTheFile) {
  try {
    LibrarySymbol("render", "vergence_no_such_entry");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("vergence_no_such_entry"), std::string::npos) << e.what();
  }
}

// An extension point resolves through the resolver installed in it, and without one it is a bug
// of the program (InternalError naming the library), never a silent null.
TEST(Extension, ResolvesThroughItsResolverAndRefusesWithoutOne) {
  static util::Extension extension("render");
  EXPECT_THROW(extension.Symbol("vergence_plot_png"), InternalError);
  extension.Install(&LibrarySymbol);
  EXPECT_EQ(extension.Symbol("vergence_plot_png"), LibrarySymbol("render", "vergence_plot_png"));
}

TEST(Library, OnlyTheTabledLibrariesLoad) {
  EXPECT_THROW(LibrarySymbol("calibration", "f"), InternalError);
  for (const PluginLibrary& p : Libraries()) {
    EXPECT_FALSE(std::string(p.brings).empty()) << p.name;
    EXPECT_FALSE(std::string(p.loaded).empty()) << p.name;
  }
}

}  // namespace
}  // namespace vergence::plugins
