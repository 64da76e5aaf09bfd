#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

#include "vergence/plugins/plugins.h"
#include "vergence/report/plot.h"
#include "vergence/sim/servo_parts.h"
#include "vergence/util/error.h"

namespace vergence::plugins {
namespace {

std::string FileOf(const std::string& library) { return "libvergence_" + library + ".so"; }

}  // namespace

std::string LibraryFolder() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&LibraryFolder), &info) == 0 || info.dli_fname == nullptr) {
    throw std::runtime_error("cannot find the folder of the vergence libraries");
  }
  return std::filesystem::path(info.dli_fname).parent_path().string();
}

const std::vector<PluginLibrary>& Libraries() {
  static const std::vector<PluginLibrary> table = {
      {"cli_calibration",
       "Ceres, glog, OpenCV calib3d/aruco/features2d, libapriltag; SQLite, zstd, lz4, bz2 (with "
       "calibration, board, planning, evidence, paper, interop, recording)",
       "the command line names calibrate, compare-calibration, simulate-log, track-markers, "
       "board, import-recording, plan-calibration, reproduce, convert, batch-merge or completion, "
       "or a "
       "batch runs one"},
      {"interop", "OpenCV core, yaml-cpp, tinyxml2", "a rig file is not vergence.rig/1 (ReadRig)"},
      {"render", "OpenCV core/imgproc, libpng, libjpeg (with imaging)", "a figure is drawn"},
      {"sim_images", "OpenCV core/imgproc (with imaging)", "a servo run uses image mode"},
  };
  return table;
}

void Install() {
  report::RenderExtension().Install(&LibrarySymbol);
  sim::internal::ImageFrontExtension().Install(&LibrarySymbol);
}

void* LibrarySymbol(const char* library_name, const char* symbol_name) {
  const std::string library = library_name, symbol = symbol_name;
  bool known = false;
  for (const PluginLibrary& p : Libraries()) known = known || library == p.name;
  VERGENCE_CHECK(known, "libvergence_" + library + ".so is not in the table of plugin libraries");
  static std::mutex mutex;
  static std::map<std::string, void*> handles;
  const std::lock_guard<std::mutex> lock(mutex);
  void*& handle = handles[library];
  const std::string path = LibraryFolder() + "/" + FileOf(library);
  if (handle == nullptr) {
    // RTLD_GLOBAL: the library's types and templates are the program's (one typeinfo for an
    // exception or a dynamic_cast across the boundary).
    handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (handle == nullptr) {
      const char* why = ::dlerror();
      throw std::runtime_error("cannot load " + path + " (" + (why ? why : "unknown reason") +
                               "): the installation is incomplete");
    }
  }
  ::dlerror();
  void* address = ::dlsym(handle, symbol.c_str());
  if (address == nullptr) {
    const char* why = ::dlerror();
    throw std::runtime_error(path + " has no " + symbol + " (" + (why ? why : "null symbol") +
                             "): the installation mixes versions");
  }
  return address;
}

}  // namespace vergence::plugins
