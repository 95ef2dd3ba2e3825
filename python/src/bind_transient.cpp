// Python bindings of the time-domain unit (include/isusim/studies/transient_study.h,
// docs/model.md §11): transient and response, each returning (summary JSON
// text, tables) as the other studies. Messages name the Python arguments.
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "convert.h"
#include "isusim/config/config.h"
#include "isusim/studies/transient_study.h"

namespace isusim::python {

using isusim::config::Config;

void bind_transient(py::module_& m) {
  m.def("transient", [](const Config& c, bool samples) {
          const isusim::UnitParams p = c.resolve();
          StudyResult r;
          {
            py::gil_scoped_release release;
            r = isusim::transient_study(p, samples);
          }
          return result_to_python(r);
        },
        py::arg("config"), py::arg("samples") = true);

  m.def("response", [](const Config& c, const std::vector<Quantity>& frequencies, const std::optional<std::string>& range,
                       const Quantity& amplitude, std::optional<int> threads) {
          std::vector<double> f;
          if (range) {
            f = isusim::parse_frequencies(*range, "response(frequencies=...)");
          } else {
            for (const Quantity& q : frequencies) {
              const std::string text = std::holds_alternative<std::string>(q)
                                           ? std::get<std::string>(q)
                                           : isusim::units::format_number(std::get<double>(q));
              const std::vector<double> one = isusim::parse_frequencies(text, "response(frequencies=...)");
              f.insert(f.end(), one.begin(), one.end());
            }
          }
          const double A = to_si(amplitude, isusim::units::Dimension::length, "response(amplitude=...)");
          const int n_threads = threads ? *threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
          check_count(n_threads, 1, 1024, "threads");
          const isusim::UnitParams p = c.resolve();
          StudyResult r;
          {
            py::gil_scoped_release release;
            r = isusim::response_study(p, f, A, n_threads, "response(amplitude=...)");
          }
          return result_to_python(r);
        },
        py::arg("config"), py::arg("frequencies"), py::arg("range"), py::arg("amplitude"), py::arg("threads"));
}

}  // namespace isusim::python
