// Python binding of the FMU export (include/isusim/fmu/archive.h, docs/fmu.md):
// the archive `isusim fmu` writes, from a Config.
#include <string>

#include "convert.h"
#include "isusim/config/config.h"
#include "isusim/fmu/archive.h"
#include "isusim/io/atomic_file.h"

namespace isusim::python {

using isusim::config::Config;

void bind_fmu(py::module_& m) {
  m.def("fmu", [](const Config& c, const std::string& path, int fmi, const std::string& package_dir,
                  const std::string& version) {
          const std::string binary = isusim::fmu::find_fmu_binary(package_dir);
          const auto archive = isusim::fmu::build_fmu(c, fmi, binary, version);
          isusim::io::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(archive.data()),
                                                                   archive.size()));
          return archive.size();
        },
        py::arg("config"), py::arg("path"), py::arg("fmi"), py::arg("package_dir"), py::arg("version"));
}

}  // namespace isusim::python
