#include "sabodem/engine/core/version.h"

#ifndef SABODEM_VERSION
#error "SABODEM_VERSION is set by engine/CMakeLists.txt"
#endif
#ifndef SABODEM_GIT_REVISION
#define SABODEM_GIT_REVISION "unknown"
#endif

namespace sabodem {

const char* version() {
  return SABODEM_VERSION;
}

const char* git_revision() {
  return SABODEM_GIT_REVISION;
}

}  // namespace sabodem
