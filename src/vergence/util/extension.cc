#include "vergence/util/extension.h"

#include "vergence/util/error.h"

namespace vergence::util {

void* Extension::Symbol(const char* symbol) const {
  const SymbolResolver resolve = resolver_.load(std::memory_order_acquire);
  VERGENCE_CHECK(resolve != nullptr, std::string("the extension point of libvergence_") + library_ +
                                         ".so has no resolver: the program must call "
                                         "plugins::Install() before it needs " +
                                         symbol);
  return resolve(library_, symbol);
}

}  // namespace vergence::util
