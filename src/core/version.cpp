#include "isusim/core/version.h"

#ifndef ISUSIM_VERSION
#error "ISUSIM_VERSION must be defined by the build (the project version)"
#endif

namespace isusim {

std::string_view version() { return ISUSIM_VERSION; }

}  // namespace isusim
