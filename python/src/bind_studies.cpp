// Python bindings of the studies (include/isusim/studies/): spring, damper,
// cycle, static, sweep, gas and calibrate, each returning (summary JSON text,
// tables); calibrate also the calibrated configuration. Messages name the
// Python arguments (`sweep(vary=...)`, `calibrate(free=...)`), not options.
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "convert.h"
#include "isusim/config/config.h"
#include "isusim/studies/bench_data.h"
#include "isusim/studies/calibration.h"
#include "isusim/studies/gas.h"

namespace isusim::python {

using isusim::config::Config;

namespace {
constexpr const char* kVary = "sweep(vary=...)";

// A sweep checked once and computed by chunks.
struct SweepSpec {
  Config base;
  std::vector<isusim::SweepAxis> axes;
};

std::vector<isusim::SweepAxis> parse_axes(const std::vector<std::string>& options, const std::string& origin) {
  std::vector<isusim::SweepAxis> axes;
  for (const auto& o : options) axes.push_back(isusim::parse_sweep_axis(o, origin));
  return axes;
}
}  // namespace

void bind_studies(py::module_& m) {
  m.def("spring", [](const Config& c, std::optional<Quantity> at) {
          const isusim::UnitParams p = c.resolve();
          std::optional<double> d;
          if (at) d = to_si(*at, isusim::units::Dimension::length, "at");
          StudyResult r;
          {
            py::gil_scoped_release release;
            r = isusim::spring_study(p, d);
          }
          return result_to_python(r);
        },
        py::arg("config"), py::arg("at") = py::none());

  m.def("damper", [](const Config& c, std::optional<Quantity> max_flow, std::optional<Quantity> at,
                     int points_per_leg) {
          const isusim::UnitParams p = c.resolve();
          std::optional<double> qmax;
          std::optional<double> q_at;
          if (max_flow) {
            qmax = to_si(*max_flow, isusim::units::Dimension::flow, "max_flow");
            if (!(*qmax > 0.0)) throw InputError(fmt::format("max_flow = {}: must be > 0",
                                                             isusim::units::format_quantity(*qmax, isusim::units::Dimension::flow)));
          }
          if (at) {
            q_at = to_si(*at, isusim::units::Dimension::flow, "at");
            if (!(*q_at >= 0.0)) throw InputError(fmt::format("at = {}: must be >= 0 (a flow magnitude)",
                                                              isusim::units::format_quantity(*q_at, isusim::units::Dimension::flow)));
          }
          check_count(points_per_leg, 1, 1000000, "points_per_leg");
          StudyResult r;
          {
            py::gil_scoped_release release;
            r = isusim::damper_study(p, qmax, q_at, points_per_leg);
          }
          return result_to_python(r);
        },
        py::arg("config"), py::arg("max_flow") = py::none(), py::arg("at") = py::none(),
        py::arg("points_per_leg") = 400);

  m.def("cycle", [](const Config& c, bool samples) {
          const isusim::UnitParams p = c.resolve();
          StudyResult r;
          {
            py::gil_scoped_release release;
            r = isusim::cycle_study(p, samples);
          }
          return result_to_python(r);
        },
        py::arg("config"), py::arg("samples") = true);

  m.def("static", [](const Config& c, int points) {
          check_count(points, 2, 1000000, "points");
          const isusim::UnitParams p = c.resolve();
          StudyResult r;
          {
            py::gil_scoped_release release;
            r = isusim::static_study(p, points);
          }
          return result_to_python(r);
        },
        py::arg("config"), py::arg("points") = 201);

  m.def("sweep", [](const Config& c, const std::vector<std::string>& options, std::optional<int> threads) {
          const int n_threads = threads ? *threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
          check_count(n_threads, 1, 1024, "threads");
          const std::vector<isusim::SweepAxis> axes = parse_axes(options, kVary);
          if (axes.empty()) throw InputError(fmt::format("{}: give at least one key to vary", kVary));
          const Config base = c;
          base.resolve();  // the base itself must be valid
          const std::size_t total = isusim::sweep_case_count(axes);
          if (total > 10000000) {
            throw InputError(fmt::format("{}: {} cases is more than the 10000000 allowed", kVary, total));
          }
          Table t;
          {
            py::gil_scoped_release release;
            t = isusim::sweep_table(base, axes, n_threads);
          }
          const std::size_t status = t.column_index("status");
          std::size_t ok = 0;
          for (std::size_t r = 0; r < t.rows(); ++r) ok += std::get<std::string>(t.at(r, status)) == "ok" ? 1 : 0;
          nlohmann::ordered_json summary{{"cases", total}, {"ok", ok}, {"failed", t.rows() - ok}, {"threads", n_threads}};
          py::dict tables;
          tables["sweep"] = table_to_python(t);
          return py::make_tuple(summary.dump(), tables);
        },
        py::arg("config"), py::arg("vary"), py::arg("threads") = py::none(),
        "`vary`: one \"KEY=FROM:TO:COUNT\" or \"KEY=V1,V2,...\" per axis (the last varies fastest).");

  // The distributed sweep (isusim.distributed): a study checked once, as
  // `isusim sweep` checks it, then computed chunk by chunk (in the workers),
  // each chunk's rows as the lines of sweep.csv.
  py::class_<SweepSpec>(m, "_SweepSpec")
      .def(py::init([](const Config& c, const std::vector<std::string>& options, const std::string& origin) {
             SweepSpec s{c, parse_axes(options, origin)};
             s.base.resolve();  // the base itself must be valid
             isusim::check_sweep_axes(s.base, s.axes);
             const std::size_t total = isusim::sweep_case_count(s.axes);
             if (total > 10000000) {
               throw InputError(fmt::format("{}: {} cases is more than the 10000000 allowed", origin, total));
             }
             return s;
           }),
           py::arg("config"), py::arg("vary"), py::arg("origin"))
      .def_property_readonly("cases", [](const SweepSpec& s) { return isusim::sweep_case_count(s.axes); })
      .def_property_readonly("header",
                             [](const SweepSpec& s) {
                               const std::vector<std::string> columns = isusim::sweep_columns(s.axes);
                               std::string header;
                               for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
                               return header;
                             },
                             "The first line of sweep.csv (no newline).")
      .def_property_readonly("axes",
                             [](const SweepSpec& s) {
                               py::list out;
                               for (const auto& a : s.axes) out.append(py::make_tuple(a.key, a.values));
                               return out;
                             },
                             "[(key, [values as text])], the last varying fastest.")
      .def("chunk",
           [](const SweepSpec& s, std::size_t first, std::size_t count) {
             isusim::SweepChunk chunk;
             {
               py::gil_scoped_release release;
               chunk = isusim::sweep_chunk(s.base, s.axes, first, count);
             }
             py::list failures;
             for (const auto& f : chunk.failures) failures.append(py::make_tuple(f.index, f.reason));
             return py::make_tuple(py::bytes(chunk.csv), chunk.ok, chunk.failed, failures);
           },
           py::arg("first"), py::arg("count"),
           "The cases [first, first + count) as the lines of sweep.csv: "
           "(bytes, ok, failed, [(case, reason) of the first failures]).");

  m.def("gas", [](const Config& c, std::optional<Quantity> pressure, std::optional<Quantity> temperature,
                  std::optional<Quantity> compress, const std::string& process) {
          const isusim::UnitParams p = c.resolve();
          isusim::GasStudyOptions o;
          if (pressure) o.pressure_Pa = to_si(*pressure, isusim::units::Dimension::pressure, "pressure");
          if (temperature) o.temperature_K = to_si(*temperature, isusim::units::Dimension::temperature, "temperature");
          if (compress) {
            o.compression_ratio = to_si(*compress, isusim::units::Dimension::dimensionless, "compress");
            if (!(*o.compression_ratio > 0.0)) {
              throw InputError(fmt::format("compress = {}: must be a volume ratio V0/V > 0 (above 1 compresses)",
                                           isusim::units::format_number(*o.compression_ratio)));
            }
          }
          if (process != "adiabatic" && process != "isothermal") {
            throw InputError(fmt::format("process = \"{}\": must be \"adiabatic\" or \"isothermal\"", process));
          }
          o.process = process == "isothermal" ? isusim::GasCompression::isothermal : isusim::GasCompression::adiabatic;
          StudyResult r;
          {
            py::gil_scoped_release release;
            r = isusim::gas_study(p, o);
          }
          return result_to_python(r);
        },
        py::arg("config"), py::arg("pressure") = py::none(), py::arg("temperature") = py::none(),
        py::arg("compress") = py::none(), py::arg("process") = "adiabatic");

  m.def("calibrate", [](const Config& c, const std::string& bench, const std::vector<std::string>& free_keys,
                        bool joint, const std::string& pressure_sign) {
          c.resolve();  // a bad configuration is reported before the bench file
          const isusim::BenchData data =
              isusim::read_bench_file(bench, isusim::parse_pressure_sign(pressure_sign, "pressure_sign"),
                                      "calibrate(pressure_sign=...)");
          isusim::CalibrationOptions options;
          options.joint = joint;
          options.free_keys = free_keys;
          options.free_name = "calibrate(free=...)";
          options.joint_name = "calibrate(joint=True)";
          isusim::CalibrationResult r;
          {
            py::gil_scoped_release release;
            r = isusim::calibrate(c, data, options);
          }
          py::tuple out = result_to_python(isusim::calibration_study(r));
          return py::make_tuple(out[0], out[1], r.calibrated);
        },
        py::arg("config"), py::arg("bench"), py::arg("free") = std::vector<std::string>{}, py::arg("joint") = false,
        py::arg("pressure_sign") = "auto");
}

}  // namespace isusim::python
