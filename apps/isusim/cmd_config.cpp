// isusim config: prints the resolved configuration as TOML that can be fed back
// (with --json, as one JSON object); with --reference, the configuration
// reference (docs/configuration.md).
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.h"

namespace isusim::cli {
namespace {

// key -> {value: text as given, si: number (or word) in the SI unit, unit: the
// SI unit, origin: where the value comes from}. A key not given has value and
// si null and an origin that says why (derived, solved, or the other key of an
// exclusive pair is given); a choice not given has its default.
nlohmann::ordered_json config_json(const config::Config& c) {
  c.resolve();  // the same validation as the TOML form
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  const auto choice_of = [&](std::string_view key) {
    const std::optional<config::RawValue> v = c.get(key);
    const config::KeySpec* s = config::find_key(key);
    return v ? v->text : s ? std::string(s->default_value) : std::string();
  };
  const auto is_set = [&](std::string_view key) { return c.get(key).has_value(); };
  for (const config::KeySpec& k : config::key_table()) {
    nlohmann::ordered_json e{{"value", nullptr}, {"si", nullptr}, {"unit", std::string(units::si_unit(k.dim))},
                             {"origin", nullptr}};
    std::optional<config::RawValue> v = c.get(k.key);
    // A key with a default that applies only under some choices is not in the
    // built-in file; where it applies (and its exclusive partner is not
    // given) it has its default.
    if (!v && !k.default_value.empty() && !k.applies_when.empty() && k.dim != units::Dimension::choice &&
        (k.exclusive_with.empty() || !is_set(k.exclusive_with)) &&
        config::condition_holds(k.applies_when, choice_of, is_set)) {
      v = config::RawValue{std::string(k.default_value), true, "built-in"};
    }
    const bool choice = k.dim == units::Dimension::choice || k.dim == units::Dimension::text;
    if (v) {
      e["value"] = v->text;
      if (choice) {
        e["si"] = v->text;
      } else if (k.dim == units::Dimension::length_list) {
        // A list of lengths: each element in m.
        nlohmann::ordered_json list = nlohmann::ordered_json::array();
        std::string_view rest = v->text;
        while (true) {
          const auto comma = rest.find(',');
          list.push_back(units::parse_quantity(rest.substr(0, comma), units::Dimension::length, k.key));
          if (comma == std::string_view::npos) break;
          rest = rest.substr(comma + 1);
        }
        e["si"] = list;
      } else if (k.dim == units::Dimension::count) {
        e["si"] = static_cast<long long>(units::parse_quantity(v->text, units::Dimension::dimensionless, k.key));
      } else {
        e["si"] = units::parse_quantity(v->text, k.dim, k.key);
      }
      e["origin"] = v->origin;
    } else if (choice) {
      e["value"] = std::string(k.default_value);
      e["si"] = std::string(k.default_value);
      e["origin"] = "built-in";
    } else {
      const bool applies = config::condition_holds(k.applies_when, choice_of, is_set);
      e["origin"] = !applies                    ? "applies only with " + config::condition_text(k.applies_when)
                    : !k.derived.empty()        ? "derived: " + std::string(k.derived)
                    : !k.exclusive_with.empty() ? "not set: " + std::string(k.exclusive_with) + " is given"
                                                : std::string("not set");
    }
    out[std::string(k.key)] = std::move(e);
  }
  return out;
}

}  // namespace

void add_config_command(CLI::App& app) {
  auto opts = std::make_shared<CommonOptions>();
  CLI::App* cmd = app.add_subcommand("config", "print the resolved configuration as TOML (defaults, file, --set)");
  cmd->add_option("-c,--config", opts->config_files, "TOML configuration file (repeatable)");
  cmd->add_option("--set", opts->assignments, "override one key (repeatable; a bare number is SI)");
  cmd->add_flag("--json", opts->json,
                "print the resolved configuration as one JSON object: key -> {value (the text as given), si (the "
                "number in the SI unit), unit (that unit), origin}");
  auto reference = std::make_shared<bool>(false);
  cmd->add_flag("--reference", *reference,
                "print the configuration reference (every key, its range, the cross-checks) as Markdown");
  cmd->callback([opts, reference]() {
    if (*reference) {
      std::cout << config::reference_markdown();
      return;
    }
    const config::Config c = load_config(*opts);
    if (opts->json) {
      std::cout << config_json(c).dump(2) << "\n";
    } else {
      std::cout << c.to_toml();
    }
  });
}

}  // namespace isusim::cli
