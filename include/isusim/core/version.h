// The version of the library (the project version of CMakeLists.txt), which
// the command line prints, every manifest records and the distributed studies
// compare between the client and each worker.
#pragma once

#include <string_view>

namespace isusim {

/// "0.1.0".
std::string_view version();

}  // namespace isusim
