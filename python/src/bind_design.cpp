// Python bindings of the design layer (include/isusim/design/): optimize,
// tolerance and fit of a design study, and synthetic rig loops. A study
// crosses as the path of its TOML file or as JSON text (the dicts of
// isusim.design); results as (summary JSON text, tables[, TOML text]).
#include <optional>
#include <string>
#include <thread>

#include "convert.h"
#include "isusim/config/config.h"
#include "isusim/design/fit.h"
#include "isusim/design/loops.h"
#include "isusim/design/optimize.h"
#include "isusim/design/tolerance.h"

namespace isusim::python {
namespace {

using isusim::config::Config;
namespace design = isusim::design;

// The study (a file, or JSON text) and its configuration over `base`.
struct Loaded {
  design::Study study;
  Config config = Config::empty();
};

Loaded load(const std::string& study, bool is_file, const std::string& base_dir, const Config& base) {
  Loaded l;
  if (is_file) {
    l.study = design::read_study_file(study);
  } else {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(study);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("study: not a table of tables and lists ({})", e.what()));
    }
    l.study = design::parse_study_json(j, "study", base_dir);
  }
  l.config = design::study_config(l.study, base);
  return l;
}

int thread_count(std::optional<int> threads) {
  const int n = threads ? *threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  check_count(n, 1, 1024, "threads");
  return n;
}

}  // namespace

void bind_design(py::module_& m) {
  m.def("optimize",
        [](const std::string& study, bool is_file, const std::string& base_dir, const Config& base, bool global_search,
           const std::string& method, int max_evals, double xtol, double ftol, int pareto, std::optional<int> threads) {
          const Loaded l = load(study, is_file, base_dir, base);
          design::OptimizeOptions o;
          o.global = global_search;
          o.method = design::parse_local_method(method, "method");
          o.max_evaluations = max_evals;
          o.xtol = xtol;
          o.ftol = ftol;
          o.pareto_points = pareto;
          o.threads = thread_count(threads);
          design::OptimizeResult r;
          {
            py::gil_scoped_release release;
            r = design::optimize_study(l.study, l.config, o);
          }
          py::tuple t = result_to_python(r.result);
          return py::make_tuple(t[0], t[1], r.optimum_toml, r.failed_evaluations);
        },
        py::arg("study"), py::arg("is_file"), py::arg("base_dir"), py::arg("config"), py::arg("global_search"),
        py::arg("method"), py::arg("max_evals"), py::arg("xtol"), py::arg("ftol"), py::arg("pareto"),
        py::arg("threads"));

  m.def("tolerance",
        [](const std::string& study, bool is_file, const std::string& base_dir, const Config& base,
           std::size_t samples, std::uint64_t seed, const std::string& sampling, bool sensitivity, int bootstrap,
           double confidence, int bins, std::optional<int> threads) {
          const Loaded l = load(study, is_file, base_dir, base);
          design::ToleranceOptions o;
          o.samples = samples;
          o.seed = seed;
          o.sampling = design::parse_sampling(sampling, "sampling");
          o.sensitivity = sensitivity;
          o.bootstrap = bootstrap;
          o.confidence = confidence;
          o.bins = bins;
          o.threads = thread_count(threads);
          design::ToleranceResult r;
          {
            py::gil_scoped_release release;
            r = design::tolerance_study(l.study, l.config, o);
          }
          py::tuple t = result_to_python(r.result);
          return py::make_tuple(t[0], t[1], r.failed_evaluations);
        },
        py::arg("study"), py::arg("is_file"), py::arg("base_dir"), py::arg("config"), py::arg("samples"),
        py::arg("seed"), py::arg("sampling"), py::arg("sensitivity"), py::arg("bootstrap"), py::arg("confidence"),
        py::arg("bins"), py::arg("threads"));

  m.def("fit",
        [](const std::string& loops, bool loops_is_file, const std::string& study, bool is_file,
           const std::string& base_dir, const Config& base, std::optional<std::string> loss,
           std::optional<Quantity> loss_scale, int max_iterations, std::optional<int> threads) {
          const Loaded l = load(study, is_file, base_dir, base);
          const design::LoopData data =
              loops_is_file ? design::read_loops_file(loops) : design::parse_loops_csv(loops, "loops");
          design::FitOptions o;
          if (loss) o.loss = design::parse_loss(*loss, "loss");
          if (loss_scale) o.loss_scale_N = to_si(*loss_scale, isusim::units::Dimension::force, "loss_scale");
          o.max_iterations = max_iterations;
          o.threads = thread_count(threads);
          design::FitResult r;
          {
            py::gil_scoped_release release;
            r = design::fit_study(l.study, l.config, data, o);
          }
          py::tuple t = result_to_python(r.result);
          return py::make_tuple(t[0], t[1], r.fitted_toml);
        },
        py::arg("loops"), py::arg("loops_is_file"), py::arg("study"), py::arg("is_file"), py::arg("base_dir"),
        py::arg("config"), py::arg("loss"), py::arg("loss_scale"), py::arg("max_iterations"), py::arg("threads"));

  m.def("bench_loops",
        [](const Config& c, const std::vector<double>& frequencies, const std::vector<double>& amplitudes, int periods,
           int samples_per_period, double noise, std::uint64_t seed) {
          design::LoopPlan p;
          p.frequencies_Hz = frequencies;
          p.amplitude_scales = amplitudes;
          p.periods = periods;
          p.samples_per_period = samples_per_period;
          p.noise = noise;
          p.seed = seed;
          StudyResult r;
          {
            py::gil_scoped_release release;
            r = design::loops_study(design::synthesize_loops(c, p), p);
          }
          return result_to_python(r);
        },
        py::arg("config"), py::arg("frequencies"), py::arg("amplitudes"), py::arg("periods"),
        py::arg("samples_per_period"), py::arg("noise"), py::arg("seed"));
}

}  // namespace isusim::python
