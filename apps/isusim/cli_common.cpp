#include "cli_common.h"

#include <fmt/format.h>
#include <iostream>
#include <sstream>

#include "isusim/core/error.h"

namespace isusim::cli {

void add_common_options(CLI::App* command, CommonOptions& o) {
  command->add_option("-c,--config", o.config_files,
                      "TOML configuration file, merged in order over the built-in one (repeatable)");
  command->add_option("--set", o.assignments,
                      "override one key: --set damper.orifice_diameter=\"4.5 mm\" (repeatable; a bare number is SI)");
  command->add_option("-o,--out", o.out_dir, "folder for the CSV and JSON files and OUT/manifest.json")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& dir) { return dir.empty() ? std::string("name an output folder, e.g. -o out") : std::string(); },
          "DIR"));
  command->add_flag("--json", o.json, "print the summary as one JSON object on stdout");
  command->add_flag("--plot", o.plot, "draw the figures of this run into OUT as PNG (python3 -m isusim plot OUT; "
                                      "needs matplotlib)");
  command->preparse_callback([command, &o](std::size_t) { set_active_command(command->get_name(), &o); });
}

void one_value_per_option(CLI::App& app) {
  for (CLI::App* command : app.get_subcommands([](CLI::App*) { return true; })) {
    for (CLI::Option* opt : command->get_options([](CLI::Option*) { return true; })) {
      if (opt->nonpositional() && opt->get_items_expected_max() > 1) {
        opt->expected(1)->allow_extra_args(false)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
      }
    }
  }
}

config::Config load_config(const CommonOptions& o) { return config::load(o.config_files, o.assignments); }

double parse_option_quantity(const std::string& text, units::Dimension dim, std::string_view option) {
  return units::parse_quantity(text, dim, option);
}

namespace {

// Engineering display of a summary value by the unit suffix of its key: a
// value shown in another unit than SI is named without the SI suffix
// ("flow_max = 84.1 L/min", never "flow_max_m3_s = 84.1 L/min").
struct Shown {
  std::string name;
  std::string text;
};

Shown show(const std::string& key, const nlohmann::ordered_json& v) {
  if (!v.is_number_float()) return {key, v.dump()};
  const double x = v.get<double>();
  struct Suffix {
    std::string_view suffix;
    double factor;
    std::string_view unit;
  };
  static constexpr Suffix kSuffixes[] = {
      {"_cycles_per_m", 1.0, "cycles/m"}, {"_n0_m3", 1e6, "1e-6 m^3"}, {"_N_s_m", 1e-3, "kN s/m"},
      {"_m3_s", 60000.0, "L/min"},        {"_Pa", 1e-6, "MPa"},        {"_N_m", 1e-3, "kN/m"},
      {"_m_s", 1.0, "m/s"},               {"_m", 1e3, "mm"},           {"_N", 1.0, "N"},
      {"_J", 1.0, "J"},                   {"_s", 1.0, "s"},            {"_Hz", 1.0, "Hz"},
      {"_K", 1.0, "K"},                   {"_kg_m3", 1.0, "kg/m^3"},   {"_W", 1.0, "W"},
      {"_m3", 1e3, "L"},
  };
  for (const auto& s : kSuffixes) {
    if (key.size() > s.suffix.size() && key.ends_with(s.suffix)) {
      return {key.substr(0, key.size() - s.suffix.size()), fmt::format("{:.6g} {}", x * s.factor, s.unit)};
    }
  }
  return {key, fmt::format("{:.6g}", x)};
}

}  // namespace

void print_human(const nlohmann::ordered_json& summary, std::ostream& out, const std::string& indent) {
  for (const auto& [key, value] : summary.items()) {
    if (value.is_object()) {
      out << indent << key << ":\n";
      print_human(value, out, indent + "  ");
    } else if (value.is_array()) {
      out << indent << key << ": " << value.size() << "\n";
      for (const auto& item : value) {
        if (!item.is_object()) {  // a list of names or numbers
          out << indent << "  - " << item.dump() << "\n";
          continue;
        }
        std::string line;
        for (const auto& [k, v] : item.items()) {
          const Shown shown = show(k, v);
          line += fmt::format("{}{}={}", line.empty() ? "" : " ", shown.name, shown.text);
        }
        out << indent << "  - " << line << "\n";
      }
    } else {
      const Shown shown = show(key, value);
      out << indent << shown.name << " = " << shown.text << "\n";
    }
  }
}

int finish(const CommonOptions& o, std::string_view command, const StudyResult& r) {
  // Every text first: a table that cannot be written (a non-finite number)
  // fails the run before any file is touched.
  const std::vector<std::pair<std::string, std::string>> files = result_files(command, r);
  std::vector<std::string> written;
  for (const auto& [name, text] : files) written.push_back(write_file(o.out_dir, name, text));
  const int status = finish_run();
  if (o.json) {
    std::cout << r.summary.dump() << "\n";
  } else {
    print_human(r.summary, std::cout);
    for (const auto& w : written) std::cout << "wrote " << w << "\n";
  }
  std::cout.flush();
  if (o.plot) plot_folder(o.out_dir, o.json);
  return status;
}

}  // namespace isusim::cli
