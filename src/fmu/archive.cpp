#include "isusim/fmu/archive.h"

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "isusim/core/error.h"
#include "isusim/core/units.h"

namespace isusim::fmu {
namespace {

using units::Dimension;

std::string xml_escape(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string num(double v) { return units::format_number(v); }

// SI base-unit exponents and display units of the FMI unit names.
struct UnitSpec {
  std::string_view base;  ///< BaseUnit attributes
  std::vector<std::pair<std::string_view, std::pair<double, double>>> display;  ///< name, (factor, offset)
};

const std::map<std::string, UnitSpec>& unit_specs() {
  static const std::map<std::string, UnitSpec> specs{
      {"m", {R"(m="1")", {{"mm", {1e3, 0}}}}},
      {"m/s", {R"(m="1" s="-1")", {}}},
      {"N", {R"(kg="1" m="1" s="-2")", {{"kN", {1e-3, 0}}}}},
      {"Pa", {R"(kg="1" m="-1" s="-2")", {{"MPa", {1e-6, 0}}, {"bar", {1e-5, 0}}}}},
      {"m3/s", {R"(m="3" s="-1")", {{"L/min", {6e4, 0}}}}},
      {"J", {R"(kg="1" m="2" s="-2")", {}}},
      {"W", {R"(kg="1" m="2" s="-3")", {}}},
      {"m3", {R"(m="3")", {{"L", {1e3, 0}}}}},
      {"kg/m3", {R"(kg="1" m="-3")", {}}},
      {"rad", {R"(rad="1")", {{"deg", {57.295779513082323, 0}}}}},
      {"K", {R"(K="1")", {{"degC", {1, -273.15}}}}},
      {"s", {R"(s="1")", {}}},
      {"Hz", {R"(s="-1")", {}}},
      {"N/m", {R"(kg="1" s="-2")", {}}},
  };
  return specs;
}

std::string unit_definitions(const std::vector<Variable>& vars) {
  std::map<std::string, bool> used;
  for (const Variable& v : vars) {
    if (!v.unit.empty()) used[v.unit] = true;
  }
  std::string out = "  <UnitDefinitions>\n";
  for (const auto& [name, _] : used) {
    const auto it = unit_specs().find(name);
    if (it == unit_specs().end()) throw InputError(fmt::format("FMU: no unit definition for \"{}\"", name));
    out += fmt::format("    <Unit name=\"{}\">\n      <BaseUnit {}/>\n", xml_escape(name), it->second.base);
    for (const auto& [dname, fo] : it->second.display) {
      out += fmt::format("      <DisplayUnit name=\"{}\" factor=\"{}\"{}/>\n", xml_escape(dname), num(fo.first),
                         fo.second != 0 ? fmt::format(" offset=\"{}\"", num(fo.second)) : std::string());
    }
    out += "    </Unit>\n";
  }
  out += "  </UnitDefinitions>\n";
  return out;
}

// The elements after the interface type, the same in both versions.
std::string common_elements(const std::vector<Variable>& vars) {
  return unit_definitions(vars) +
         "  <LogCategories>\n"
         "    <Category name=\"logStatusWarning\" description=\"states outside the model's validity (cavitation)\"/>\n"
         "    <Category name=\"logStatusError\" description=\"rejected parameters, inputs and failed steps\"/>\n"
         "  </LogCategories>\n"
         "  <DefaultExperiment startTime=\"0\" stepSize=\"0.001\"/>\n";
}

std::string_view causality_name(Causality c) {
  switch (c) {
    case Causality::independent: return "independent";
    case Causality::input: return "input";
    case Causality::output: return "output";
    case Causality::parameter: return "parameter";
  }
  return "output";
}

std::string variability_of(const Variable& v) {
  if (v.causality == Causality::parameter) return "fixed";
  return v.continuous ? "continuous" : "discrete";
}

// The value attributes (unit, start, min, max) shared by both versions.
std::string value_attributes(const Variable& v, bool with_unit) {
  std::string a;
  if (with_unit && !v.unit.empty()) a += fmt::format(" unit=\"{}\"", xml_escape(v.unit));
  const bool has_start = v.causality == Causality::input || v.causality == Causality::parameter;
  const auto value = [&](double x) { return v.type == ValueType::int32 ? fmt::format("{}", static_cast<long>(x)) : num(x); };
  if (v.min) a += fmt::format(" min=\"{}\"", value(*v.min));
  if (v.max) a += fmt::format(" max=\"{}\"", value(*v.max));
  if (has_start) a += fmt::format(" start=\"{}\"", value(v.start));
  return a;
}

std::string fmi3_description(const std::vector<Variable>& vars, std::string_view token, std::string_view tool) {
  std::string x;
  x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format(
      "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"isusim\" instantiationToken=\"{}\"\n"
      "  description=\"Hydropneumatic in-arm suspension unit in the time domain (isusim, docs/fmu.md)\"\n"
      "  generationTool=\"isusim {}\" variableNamingConvention=\"structured\">\n",
      xml_escape(token), xml_escape(tool));
  x += fmt::format(
      "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"true\" "
      "canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\"/>\n",
      kModelIdentifier);
  x += common_elements(vars);
  x += "  <ModelVariables>\n";
  for (const Variable& v : vars) {
    const std::string_view element = v.type == ValueType::int32 ? "Int32" : "Float64";
    x += fmt::format("    <{} name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{}\"{} description=\"{}\"/>\n",
                     element, xml_escape(v.name), v.value_reference, causality_name(v.causality), variability_of(v),
                     value_attributes(v, v.type == ValueType::float64), xml_escape(v.description));
  }
  x += "  </ModelVariables>\n  <ModelStructure>\n";
  for (const Variable& v : vars) {
    if (v.causality == Causality::output) x += fmt::format("    <Output valueReference=\"{}\"/>\n", v.value_reference);
  }
  for (const Variable& v : vars) {
    if (v.causality == Causality::output) {
      x += fmt::format("    <InitialUnknown valueReference=\"{}\"/>\n", v.value_reference);
    }
  }
  x += "  </ModelStructure>\n</fmiModelDescription>\n";
  return x;
}

std::string fmi2_description(const std::vector<Variable>& vars, std::string_view token, std::string_view tool) {
  std::string x;
  x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format(
      "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"isusim\" guid=\"{}\"\n"
      "  description=\"Hydropneumatic in-arm suspension unit in the time domain (isusim, docs/fmu.md)\"\n"
      "  generationTool=\"isusim {}\" variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">\n",
      xml_escape(token), xml_escape(tool));
  x += fmt::format(
      "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"true\" "
      "canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\"/>\n",
      kModelIdentifier);
  x += common_elements(vars);
  x += "  <ModelVariables>\n";
  std::vector<std::size_t> outputs;  // 1-based indices
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const Variable& v = vars[i];
    if (v.causality == Causality::output) outputs.push_back(i + 1);
    std::string initial;
    if (v.causality == Causality::output) initial = " initial=\"calculated\"";
    if (v.causality == Causality::parameter) initial = " initial=\"exact\"";
    x += fmt::format("    <!-- index {} -->\n", i + 1);
    x += fmt::format("    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" "
                     "variability=\"{}\"{}>\n",
                     xml_escape(v.name), v.value_reference, xml_escape(v.description), causality_name(v.causality),
                     variability_of(v), initial);
    x += fmt::format("      <{}{}/>\n", v.type == ValueType::int32 ? "Integer" : "Real",
                     value_attributes(v, v.type == ValueType::float64));
    x += "    </ScalarVariable>\n";
  }
  x += "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n";
  for (const std::size_t i : outputs) x += fmt::format("      <Unknown index=\"{}\"/>\n", i);
  x += "    </Outputs>\n    <InitialUnknowns>\n";
  for (const std::size_t i : outputs) x += fmt::format("      <Unknown index=\"{}\"/>\n", i);
  x += "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n";
  return x;
}

std::uint64_t fnv1a(std::string_view s, std::uint64_t h) {
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

void put16(std::vector<std::uint8_t>& b, std::uint32_t v) {
  b.push_back(static_cast<std::uint8_t>(v & 0xff));
  b.push_back(static_cast<std::uint8_t>((v >> 8) & 0xff));
}
void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  put16(b, v & 0xffff);
  put16(b, v >> 16);
}

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

}  // namespace

std::string platform_folder(int fmi_version) { return fmi_version == 2 ? "linux64" : "x86_64-linux"; }

std::string resources_toml(const config::Config& cfg) {
  config::Config c = cfg;
  for (const config::KeySpec& k : config::key_table()) {
    if (k.key.starts_with("motion.") && k.key != "motion.full_jounce" && k.key != "motion.full_rebound") c.unset(k.key);
  }
  return c.to_toml();
}

std::string instantiation_token(std::string_view text) {
  const std::uint64_t a = fnv1a(text, 0xcbf29ce484222325ULL);
  const std::uint64_t b = fnv1a(text, a ^ 0x9e3779b97f4a7c15ULL);
  return fmt::format("{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}", a >> 32, (a >> 16) & 0xffff, a & 0xffff, b >> 48,
                     b & 0xffffffffffffULL);
}

std::string model_description_xml(const std::vector<Variable>& vars, int fmi_version, std::string_view token,
                                  std::string_view tool) {
  if (fmi_version == 3) return fmi3_description(vars, token, tool);
  if (fmi_version == 2) return fmi2_description(vars, token, tool);
  throw InputError(fmt::format("--fmi {}: the FMI version must be 2 or 3", fmi_version));
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xffU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

std::vector<std::uint8_t> stored_zip(const std::vector<ZipEntry>& entries) {
  // APPNOTE 6.3: local file header + data per entry, then the central
  // directory and its end record. Version 2.0, method 0 (stored), no data
  // descriptor, DOS time 00:00 and date 1980-01-01.
  constexpr std::uint32_t kDosDate = (0 << 9) | (1 << 5) | 1;
  std::vector<std::uint8_t> out;
  std::vector<std::uint8_t> central;
  for (const ZipEntry& e : entries) {
    if (e.data.size() >= 0xFFFFFFFFULL || out.size() >= 0xFFFFFFFFULL) throw InputError("zip: an entry too large (no ZIP64)");
    const std::uint32_t crc = crc32(e.data.data(), e.data.size());
    const auto size = static_cast<std::uint32_t>(e.data.size());
    const auto offset = static_cast<std::uint32_t>(out.size());
    const auto name_length = static_cast<std::uint32_t>(e.name.size());
    put32(out, 0x04034b50);
    put16(out, 20);
    put16(out, 0);  // flags
    put16(out, 0);  // stored
    put16(out, 0);  // time
    put16(out, kDosDate);
    put32(out, crc);
    put32(out, size);
    put32(out, size);
    put16(out, name_length);
    put16(out, 0);
    out.insert(out.end(), e.name.begin(), e.name.end());
    out.insert(out.end(), e.data.begin(), e.data.end());

    put32(central, 0x02014b50);
    put16(central, (3 << 8) | 20);  // made by: UNIX, 2.0
    put16(central, 20);
    put16(central, 0);
    put16(central, 0);
    put16(central, 0);
    put16(central, kDosDate);
    put32(central, crc);
    put32(central, size);
    put32(central, size);
    put16(central, name_length);
    put16(central, 0);  // extra
    put16(central, 0);  // comment
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    const bool executable = e.name.ends_with(".so");
    put32(central, (executable ? 0100755U : 0100644U) << 16);  // external: UNIX mode
    put32(central, offset);
    central.insert(central.end(), e.name.begin(), e.name.end());
  }
  const auto central_offset = static_cast<std::uint32_t>(out.size());
  const auto central_size = static_cast<std::uint32_t>(central.size());
  out.insert(out.end(), central.begin(), central.end());
  put32(out, 0x06054b50);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint32_t>(entries.size()));
  put16(out, static_cast<std::uint32_t>(entries.size()));
  put32(out, central_size);
  put32(out, central_offset);
  put16(out, 0);
  return out;
}

std::vector<std::uint8_t> build_fmu(const config::Config& cfg, int fmi_version, const std::string& binary_path,
                                    std::string_view tool_version) {
  if (fmi_version != 2 && fmi_version != 3) {
    throw InputError(fmt::format("--fmi {}: the FMI version must be 2 or 3", fmi_version));
  }
  const std::string toml = resources_toml(cfg);
  config::Config carried = config::Config::defaults();
  carried.merge_toml(toml, "resources/config.toml");
  const std::vector<Variable> vars = fmu_variables(carried);
  const std::string token = instantiation_token(toml);

  std::ifstream in(binary_path, std::ios::binary);
  if (!in) throw InputError(fmt::format("the FMU's shared library {} cannot be read", binary_path));
  std::vector<std::uint8_t> binary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad() || binary.empty()) throw InputError(fmt::format("the FMU's shared library {} cannot be read", binary_path));

  std::vector<ZipEntry> entries;
  entries.push_back({"modelDescription.xml", bytes_of(model_description_xml(vars, fmi_version, token, tool_version))});
  entries.push_back({fmt::format("binaries/{}/{}.so", platform_folder(fmi_version), kModelIdentifier), std::move(binary)});
  entries.push_back({fmt::format("resources/{}", kResourceConfig), bytes_of(toml)});
  return stored_zip(entries);
}

std::string find_fmu_binary(const std::string& program_dir) {
  std::vector<std::string> tried;
  if (const char* env = std::getenv("ISUSIM_FMU_BINARY"); env && *env) {
    if (std::filesystem::is_regular_file(env)) return env;
    tried.push_back(fmt::format("{} (ISUSIM_FMU_BINARY)", env));
  }
  namespace fs = std::filesystem;
  const fs::path dir = program_dir;
  for (const fs::path& rel : {fs::path("../lib/isusim/isusim-fmu.so"), fs::path("../../../isusim/isusim-fmu.so"),
                             fs::path("isusim-fmu.so")}) {
    const fs::path p = (dir / rel).lexically_normal();
    if (fs::is_regular_file(p)) return p.string();
    tried.push_back(p.string());
  }
#ifdef ISUSIM_FMU_BUILD_BINARY
  if (fs::is_regular_file(ISUSIM_FMU_BUILD_BINARY)) return ISUSIM_FMU_BUILD_BINARY;
  tried.push_back(ISUSIM_FMU_BUILD_BINARY);
#endif
  std::string list;
  for (const auto& t : tried) list += "\n  " + t;
  throw InputError(fmt::format("the FMU's shared library isusim-fmu.so was not found; looked at:{}\n"
                               "(build the target isusim_fmu, or set ISUSIM_FMU_BINARY)",
                               list));
}

}  // namespace isusim::fmu
