// Every test program fills the extension points the way the vergence binary does
// (plugins/plugins.h), before any test runs: figures and image-mode servo runs resolve their
// libraries on first use. Installing loads nothing.
#include "vergence/plugins/plugins.h"

namespace {

const bool kInstalled = [] {
  vergence::plugins::Install();
  return true;
}();

}  // namespace
