// Libraries loaded on use (util/library.h): found beside libvergence_util.so, loaded once,
// and a missing library or symbol is an error that names the file (an installation fault).
#include "vergence/util/library.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace vergence::util {
namespace {

TEST(Library, FolderIsTheOneOfTheUtilLibrary) {
  const std::filesystem::path folder = LibraryFolder();
  EXPECT_TRUE(std::filesystem::exists(folder / "libvergence_util.so")) << folder;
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

TEST(Library, MissingLibraryOrSymbolNamesTheFile) {
  try {
    LibrarySymbol("no_such_module", "f");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("libvergence_no_such_module.so"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("installation is incomplete"), std::string::npos);
  }
  try {
    LibrarySymbol("render", "vergence_no_such_entry");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("vergence_no_such_entry"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vergence::util
