#include "vergence/util/library.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

namespace vergence::util {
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

void* LibrarySymbol(const std::string& library, const std::string& symbol) {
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

}  // namespace vergence::util
