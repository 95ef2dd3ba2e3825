// The FMU through its C interface, as an importer sees it (docs/fmu.md):
// `isusim fmu` writes the archive, `unzip` unpacks it, and a small driver of
// our own dlopen()s binaries/<platform>/isusim.so and runs the FMI calling
// sequence (instantiate, parameters, initialisation, steps, state get/set,
// terminate, free) for FMI 3.0 and 2.0. The reference is `isusim transient`
// on the same motion: a motion file of the wheel positions at the
// communication points joined by straight lines (motion.interpolation =
// "linear"), the motion the FMU sees when the master sets W_D and the
// interval's slope W_D_dot at each point. Also: modelDescription.xml against
// the standard's XSD (xmllint), two instances in one process, a saved state
// restored bit for bit, a parameter outside its range, and the independent
// importer fmusim where it exists.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/fmu/archive.h"
#include "isusim/fmu/fmi_functions.h"
#include "isusim/motion/motion.h"
#include "isusim/motion/motion_file.h"

namespace fs = std::filesystem;

namespace {

// ---- Files and processes -------------------------------------------------

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("isusim-test-fmu-{}-{}", name, ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Runs a shell command; its exit status.
int run(const std::string& command) {
  const int s = std::system(command.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : 128;
}

std::string shell_arg(const fs::path& p) { return fmt::format("'{}'", p.string()); }

// ---- Motions on the communication grid -----------------------------------

// W_D at t_k = t0 + k h and the slope of the interval that starts there
// (the last point repeats the last slope).
struct GridMotion {
  std::vector<double> t;
  std::vector<double> W;
  std::vector<double> v;
};

GridMotion on_grid(const std::function<double(double)>& W_of, double duration_s, double h_s) {
  GridMotion m;
  const auto n = static_cast<long>(std::llround(duration_s / h_s));
  for (long k = 0; k <= n; ++k) {
    m.t.push_back(static_cast<double>(k) * h_s);
    m.W.push_back(W_of(m.t.back()));
  }
  for (std::size_t k = 0; k + 1 < m.t.size(); ++k) m.v.push_back((m.W[k + 1] - m.W[k]) / (m.t[k + 1] - m.t[k]));
  m.v.push_back(m.v.back());
  return m;
}

isusim::UnitParams default_params() { return isusim::config::Config::defaults().resolve(); }

// The paper's motion (Eq. 9) at frequency f: one period.
GridMotion paper_motion(double f_Hz, double h_s) {
  isusim::MotionParams mp = default_params().motion;
  mp.frequency_Hz = f_Hz;
  const isusim::WheelMotion m = isusim::make_motion(mp);
  return on_grid([&](double t) { return isusim::wheel_state(m, t).displacement_m; }, 1.0 / f_Hz, h_s);
}

// The repository's seeded random road (python/isusim/road.py), its first `duration_s`.
GridMotion road_motion(double duration_s, double h_s) {
  static const fs::path file = [] {
    const fs::path dir = fresh_dir("road");
    const std::string cmd = fmt::format(
        "/usr/bin/python3 -c \"import sys; sys.path.insert(0, '{}/python/isusim'); import road; "
        "road.write_examples('{}')\" > /dev/null",
        ISUSIM_SOURCE_DIR, dir.string());
    EXPECT_EQ(run(cmd), 0) << cmd;
    return dir / "random-road.csv";
  }();
  const isusim::TabulatedMotion spline(isusim::read_motion_file(file.string()));
  return on_grid([&](double t) { return spline.at(t).displacement_m; }, duration_s, h_s);
}

// ---- The reference: isusim transient on the linear motion file -------------

struct Reference {
  std::vector<double> t;
  std::vector<double> F_w;
  double dissipated_J = 0;  // damper and friction, over the record
  double input_J = 0;
};

Reference transient_reference(const GridMotion& m, double h_s, const std::string& sets, const std::string& tag) {
  const fs::path dir = fresh_dir("reference-" + tag);
  std::string csv = "t_s,W_D_m\n";
  for (std::size_t k = 0; k < m.t.size(); ++k) csv += fmt::format("{:.17g},{:.17g}\n", m.t[k], m.W[k]);
  write_text(dir / "motion.csv", csv);
  write_text(dir / "unit.toml", fmt::format("[motion]\nkind = \"file\"\nfile = \"motion.csv\"\ninterpolation = "
                                            "\"linear\"\n\n[simulation]\noutput_rate = {:.17g}\n",
                                            1.0 / h_s));
  const std::string cmd = fmt::format("{} transient -c {} {} -o {} --json > /dev/null", ISUSIM_BINARY,
                                      shell_arg(dir / "unit.toml"), sets, shell_arg(dir / "out"));
  EXPECT_EQ(run(cmd), 0) << cmd;
  Reference r;
  std::istringstream lines(read_text(dir / "out" / "transient.csv"));
  std::string line;
  std::getline(lines, line);
  std::vector<std::string> header;
  for (std::stringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t it = col("t_s");
  const std::size_t iF = col("F_w_N");
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    for (std::stringstream c(line); std::getline(c, line, ',');) cells.push_back(line);
    r.t.push_back(std::stod(cells.at(it)));
    r.F_w.push_back(std::stod(cells.at(iF)));
  }
  const auto summary = nlohmann::json::parse(read_text(dir / "out" / "transient.json"));
  r.dissipated_J = summary["damper_dissipation_J"].get<double>() + summary["friction_dissipation_J"].get<double>();
  r.input_J = summary["energy_J"].get<double>();
  return r;
}

// ---- The FMU archive --------------------------------------------------------

struct Archive {
  fs::path root;          // the unzipped archive
  std::string token;      // instantiationToken / guid
  std::map<std::string, unsigned> refs;  // value references by name
  fs::path binary;
};

Archive make_fmu(int version, const std::string& sets, const std::string& tag) {
  const fs::path dir = fresh_dir(fmt::format("fmu{}-{}", version, tag));
  const std::string cmd = fmt::format("{} fmu --fmi {} {} -o {} > /dev/null", ISUSIM_BINARY, version, sets,
                                      shell_arg(dir / "isu.fmu"));
  EXPECT_EQ(run(cmd), 0) << cmd;
  EXPECT_EQ(run(fmt::format("cd {} && mkdir -p unzipped && cd unzipped && unzip -q ../isu.fmu", shell_arg(dir))), 0);
  Archive a;
  a.root = dir / "unzipped";
  const std::string xml = read_text(a.root / "modelDescription.xml");
  std::smatch m;
  const std::regex token(version == 3 ? R"re(instantiationToken="([^"]+)")re" : R"re(guid="([^"]+)")re");
  EXPECT_TRUE(std::regex_search(xml, m, token));
  a.token = m[1];
  const std::regex var(R"re(name="([^"]+)" valueReference="(\d+)")re");
  for (auto i = std::sregex_iterator(xml.begin(), xml.end(), var); i != std::sregex_iterator(); ++i) {
    a.refs[(*i)[1]] = static_cast<unsigned>(std::stoul((*i)[2]));
  }
  a.binary = a.root / "binaries" / (version == 3 ? "x86_64-linux" : "linux64") / "isusim.so";
  return a;
}

// The archive of the built-in configuration, made once per FMI version for the tests that do not edit it.
const Archive& default_fmu(int version) {
  static std::map<int, Archive> archives;
  auto it = archives.find(version);
  if (it == archives.end()) it = archives.emplace(version, make_fmu(version, "", "default")).first;
  return it->second;
}

// ---- A small importer of our own -------------------------------------------

template <class F>
F symbol(void* lib, const char* name) {
  void* p = dlsym(lib, name);
  if (!p) throw std::runtime_error(fmt::format("the FMU does not export {}", name));
  return reinterpret_cast<F>(p);
}

// One FMU instance behind the calls both versions share; every call's status is returned.
class Driver {
 public:
  virtual ~Driver() = default;
  virtual int set_real(unsigned vr, double v) = 0;
  virtual int get_real(unsigned vr, double& v) = 0;
  virtual int enter_initialization(double t0) = 0;
  virtual int exit_initialization() = 0;
  virtual int step(double t, double h) = 0;
  virtual int get_state() = 0;   // into the driver's saved state
  virtual int set_state() = 0;   // from it
  virtual int serialize(std::vector<char>& bytes) = 0;      // the saved state
  virtual int deserialize(const std::vector<char>& bytes) = 0;  // into the saved state
  virtual int terminate() = 0;
  bool ok() const { return valid; }
  std::vector<std::string> log;  // the FMU's messages
 protected:
  bool valid = false;
};

#define DECLARE(name) decltype(&name) name##_ = symbol<decltype(&name)>(lib_, #name)

class Fmi3Driver final : public Driver {
 public:
  Fmi3Driver(const Archive& a, const std::string& name) : lib_(dlopen(a.binary.c_str(), RTLD_NOW | RTLD_LOCAL)) {
    if (!lib_) throw std::runtime_error(dlerror());
    EXPECT_STREQ(fmi3GetVersion_(), "3.0");
    const std::string resources = (a.root / "resources").string() + "/";
    inst_ = fmi3InstantiateCoSimulation_(name.c_str(), a.token.c_str(), resources.c_str(), false, false, false, false,
                                         nullptr, 0, this, &Fmi3Driver::logger, nullptr);
    valid = inst_ != nullptr;
  }
  ~Fmi3Driver() override {
    if (state_) fmi3FreeFMUState_(inst_, &state_);
    if (inst_) fmi3FreeInstance_(inst_);
    dlclose(lib_);
  }
  int set_real(unsigned vr, double v) override { return fmi3SetFloat64_(inst_, &vr, 1, &v, 1); }
  int get_real(unsigned vr, double& v) override { return fmi3GetFloat64_(inst_, &vr, 1, &v, 1); }
  int enter_initialization(double t0) override { return fmi3EnterInitializationMode_(inst_, false, 0, t0, false, 0); }
  int exit_initialization() override { return fmi3ExitInitializationMode_(inst_); }
  int step(double t, double h) override {
    bool event = true;
    bool terminate = true;
    bool early = true;
    double last = 0;
    const int s = fmi3DoStep_(inst_, t, h, true, &event, &terminate, &early, &last);
    EXPECT_FALSE(event || terminate || early);
    return s;
  }
  int get_state() override { return fmi3GetFMUState_(inst_, &state_); }
  int set_state() override { return fmi3SetFMUState_(inst_, state_); }
  int serialize(std::vector<char>& bytes) override {
    size_t n = 0;
    if (const int s = fmi3SerializedFMUStateSize_(inst_, state_, &n); s != fmi3OK) return s;
    bytes.assign(n, 0);
    return fmi3SerializeFMUState_(inst_, state_, reinterpret_cast<fmi3Byte*>(bytes.data()), n);
  }
  int deserialize(const std::vector<char>& bytes) override {
    return fmi3DeserializeFMUState_(inst_, reinterpret_cast<const fmi3Byte*>(bytes.data()), bytes.size(), &state_);
  }
  int terminate() override { return fmi3Terminate_(inst_); }

 private:
  static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    static_cast<Fmi3Driver*>(env)->log.push_back(fmt::format("[{}] {}: {}", static_cast<int>(status), category, message));
  }
  void* lib_;
  DECLARE(fmi3GetVersion);
  DECLARE(fmi3InstantiateCoSimulation);
  DECLARE(fmi3FreeInstance);
  DECLARE(fmi3SetFloat64);
  DECLARE(fmi3GetFloat64);
  DECLARE(fmi3EnterInitializationMode);
  DECLARE(fmi3ExitInitializationMode);
  DECLARE(fmi3DoStep);
  DECLARE(fmi3GetFMUState);
  DECLARE(fmi3SetFMUState);
  DECLARE(fmi3FreeFMUState);
  DECLARE(fmi3SerializedFMUStateSize);
  DECLARE(fmi3SerializeFMUState);
  DECLARE(fmi3DeserializeFMUState);
  DECLARE(fmi3Terminate);
  fmi3Instance inst_ = nullptr;
  fmi3FMUState state_ = nullptr;
};

class Fmi2Driver final : public Driver {
 public:
  Fmi2Driver(const Archive& a, const std::string& name) : lib_(dlopen(a.binary.c_str(), RTLD_NOW | RTLD_LOCAL)) {
    if (!lib_) throw std::runtime_error(dlerror());
    EXPECT_STREQ(fmi2GetVersion_(), "2.0");
    EXPECT_STREQ(fmi2GetTypesPlatform_(), "default");
    callbacks_.logger = &Fmi2Driver::logger;
    callbacks_.allocateMemory = std::calloc;
    callbacks_.freeMemory = std::free;
    callbacks_.componentEnvironment = this;
    const std::string uri = "file://" + (a.root / "resources").string();
    inst_ = fmi2Instantiate_(name.c_str(), fmi2CoSimulation, a.token.c_str(), uri.c_str(), &callbacks_, fmi2False,
                             fmi2False);
    valid = inst_ != nullptr;
  }
  ~Fmi2Driver() override {
    if (state_) fmi2FreeFMUstate_(inst_, &state_);
    if (inst_) fmi2FreeInstance_(inst_);
    dlclose(lib_);
  }
  int set_real(unsigned vr, double v) override { return fmi2SetReal_(inst_, &vr, 1, &v); }
  int get_real(unsigned vr, double& v) override { return fmi2GetReal_(inst_, &vr, 1, &v); }
  int enter_initialization(double t0) override {
    if (const int s = fmi2SetupExperiment_(inst_, fmi2False, 0, t0, fmi2False, 0); s != fmi2OK) return s;
    return fmi2EnterInitializationMode_(inst_);
  }
  int exit_initialization() override { return fmi2ExitInitializationMode_(inst_); }
  int step(double t, double h) override { return fmi2DoStep_(inst_, t, h, fmi2True); }
  int get_state() override { return fmi2GetFMUstate_(inst_, &state_); }
  int set_state() override { return fmi2SetFMUstate_(inst_, state_); }
  int serialize(std::vector<char>& bytes) override {
    size_t n = 0;
    if (const int s = fmi2SerializedFMUstateSize_(inst_, state_, &n); s != fmi2OK) return s;
    bytes.assign(n, 0);
    return fmi2SerializeFMUstate_(inst_, state_, bytes.data(), n);
  }
  int deserialize(const std::vector<char>& bytes) override {
    return fmi2DeSerializeFMUstate_(inst_, bytes.data(), bytes.size(), &state_);
  }
  int terminate() override { return fmi2Terminate_(inst_); }

 private:
  static void logger(fmi2ComponentEnvironment env, fmi2String, fmi2Status status, fmi2String category,
                     fmi2String message, ...) {
    char buffer[4096];
    va_list args;
    va_start(args, message);
    std::vsnprintf(buffer, sizeof buffer, message, args);
    va_end(args);
    static_cast<Fmi2Driver*>(env)->log.push_back(fmt::format("[{}] {}: {}", static_cast<int>(status), category, buffer));
  }
  void* lib_;
  DECLARE(fmi2GetVersion);
  DECLARE(fmi2GetTypesPlatform);
  DECLARE(fmi2Instantiate);
  DECLARE(fmi2FreeInstance);
  DECLARE(fmi2SetupExperiment);
  DECLARE(fmi2SetReal);
  DECLARE(fmi2GetReal);
  DECLARE(fmi2EnterInitializationMode);
  DECLARE(fmi2ExitInitializationMode);
  DECLARE(fmi2DoStep);
  DECLARE(fmi2GetFMUstate);
  DECLARE(fmi2SetFMUstate);
  DECLARE(fmi2FreeFMUstate);
  DECLARE(fmi2SerializedFMUstateSize);
  DECLARE(fmi2SerializeFMUstate);
  DECLARE(fmi2DeSerializeFMUstate);
  DECLARE(fmi2Terminate);
  fmi2CallbackFunctions callbacks_{};
  fmi2Component inst_ = nullptr;
  fmi2FMUstate state_ = nullptr;
};

std::unique_ptr<Driver> open(int version, const Archive& a, const std::string& name) {
  if (version == 3) return std::make_unique<Fmi3Driver>(a, name);
  return std::make_unique<Fmi2Driver>(a, name);
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// The outputs at one communication point.
struct Point {
  double F_w = 0;
  double p_m = 0;
  double E_damping = 0;
  double W_input = 0;
};

// Initialises `d` at the motion's first point (W_D, W_D_dot set in the initialisation mode).
void initialise(Driver& d, const Archive& a, const GridMotion& m) {
  ASSERT_EQ(d.enter_initialization(m.t[0]), 0) << joined(d.log);
  ASSERT_EQ(d.set_real(a.refs.at("W_D"), m.W[0]), 0);
  ASSERT_EQ(d.set_real(a.refs.at("W_D_dot"), m.v[0]), 0);
  ASSERT_EQ(d.exit_initialization(), 0) << joined(d.log);
}

Point read_point(Driver& d, const Archive& a) {
  Point p;
  EXPECT_EQ(d.get_real(a.refs.at("F_w"), p.F_w), 0) << joined(d.log);
  EXPECT_EQ(d.get_real(a.refs.at("p_m"), p.p_m), 0);
  EXPECT_EQ(d.get_real(a.refs.at("E_damping"), p.E_damping), 0);
  EXPECT_EQ(d.get_real(a.refs.at("W_input"), p.W_input), 0);
  return p;
}

// The step from point k: inputs of point k set, doStep, the outputs at k + 1
// read before the next inputs are set (as fmusim does).
Point advance(Driver& d, const Archive& a, const GridMotion& m, std::size_t k) {
  EXPECT_EQ(d.set_real(a.refs.at("W_D"), m.W[k]), 0);
  EXPECT_EQ(d.set_real(a.refs.at("W_D_dot"), m.v[k]), 0);
  EXPECT_EQ(d.step(m.t[k], m.t[k + 1] - m.t[k]), 0) << joined(d.log);
  return read_point(d, a);
}

// The whole motion through one instance: the outputs at every communication point.
std::vector<Point> drive(Driver& d, const Archive& a, const GridMotion& m) {
  std::vector<Point> out;
  initialise(d, a, m);
  out.push_back(read_point(d, a));
  for (std::size_t k = 0; k + 1 < m.t.size(); ++k) out.push_back(advance(d, a, m, k));
  EXPECT_EQ(d.terminate(), 0);
  return out;
}

double max_relative_error(const std::vector<Point>& fmu, const Reference& ref) {
  EXPECT_EQ(fmu.size(), ref.F_w.size());
  double worst = 0;
  for (std::size_t k = 0; k < std::min(fmu.size(), ref.F_w.size()); ++k) {
    worst = std::max(worst, std::fabs(fmu[k].F_w - ref.F_w[k]) / std::fabs(ref.F_w[k]));
  }
  return worst;
}

struct Case {
  std::string name;
  std::function<GridMotion(double)> motion;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c{
      {"paper 0.5 Hz", [](double h) { return paper_motion(0.5, h); }},
      {"paper 1.0 Hz", [](double h) { return paper_motion(1.0, h); }},
      {"random road, 3 s", [](double h) { return road_motion(3.0, h); }},
  };
  return c;
}

}  // namespace

TEST(FmuArchive, ModelDescriptionValidAgainstTheStandardsSchema) {
  for (const int version : {3, 2}) {
    const Archive a = make_fmu(version, "", "xsd");
    const std::string xsd = fmt::format("{}/data/fmi/{}.0/fmi{}ModelDescription.xsd", ISUSIM_SOURCE_DIR, version, version);
    EXPECT_EQ(run(fmt::format("xmllint --noout --schema {} {} 2> /dev/null", shell_arg(xsd),
                              shell_arg(a.root / "modelDescription.xml"))),
              0)
        << "FMI " << version;
    EXPECT_TRUE(fs::is_regular_file(a.binary));
    EXPECT_TRUE(fs::is_regular_file(a.root / "resources" / "config.toml"));
    // The interface of the issue: inputs, outputs, and the parameters named by their keys.
    for (const char* name : {"W_D", "W_D_dot", "F_w", "p_m", "p_g", "Q0", "s_dm", "mode", "E_damping", "W_input",
                             "damper.orifice_diameter", "spring.pre_deflection", "gas.static_load", "damper.C1",
                             "damper.C3", "hydraulics.bulk_modulus"}) {
      EXPECT_TRUE(a.refs.count(name)) << name << " in FMI " << version;
    }
    const std::string xml = read_text(a.root / "modelDescription.xml");
    for (const char* unit : {"name=\"m\"", "name=\"m/s\"", "name=\"N\"", "name=\"Pa\"", "name=\"m3/s\"", "name=\"J\""}) {
      EXPECT_NE(xml.find(std::string("<Unit ") + unit), std::string::npos) << unit;
    }
  }
}

TEST(FmuArchive, Crc32OfTheStandardCheckString) {
  // The check value of CRC-32 (ISO 3309, as zip uses it) for the ASCII digits 1 to 9.
  const std::string digits = "123456789";
  EXPECT_EQ(isusim::fmu::crc32(reinterpret_cast<const std::uint8_t*>(digits.data()), digits.size()), 0xCBF43926U);
}

TEST(FmuArchive, AnEditedConfigurationIsRefusedAtInstantiation) {
  for (const int version : {3, 2}) {
    Archive a = make_fmu(version, "", "token");
    a.token[1] = a.token[1] == '0' ? '1' : '0';
    const auto d = open(version, a, "token");
    EXPECT_FALSE(d->ok());
    EXPECT_NE(joined(d->log).find("does not match"), std::string::npos) << joined(d->log);
  }
}

// F_w of both FMI versions against isusim transient on every case, at communication step h.
static void force_equals_transient(double h) {
  {
    for (const Case& c : cases()) {
      const GridMotion m = c.motion(h);
      const Reference ref = transient_reference(m, h, "", "equal");
      ASSERT_EQ(ref.t.size(), m.t.size()) << c.name;
      for (const int version : {3, 2}) {
        const Archive& a = default_fmu(version);
        const auto d = open(version, a, "equal");
        ASSERT_TRUE(d->ok()) << joined(d->log);
        const auto start = std::chrono::steady_clock::now();
        const std::vector<Point> out = drive(*d, a, m);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double error = max_relative_error(out, ref);
        std::cout << fmt::format("FMI {}, {}, h = {} ms: max |F_w - transient| / |F_w| = {:.3g} over {} points; "
                                 "{:.3g} us per communication step\n",
                                 version, c.name, h * 1e3, error, out.size(), seconds / (out.size() - 1) * 1e6);
        EXPECT_LE(error, 1e-6) << c.name << ", FMI " << version << ", h = " << h;
        EXPECT_NEAR(out.back().E_damping, ref.dissipated_J, 1e-6 * ref.dissipated_J) << c.name;
        EXPECT_NEAR(out.back().W_input, ref.input_J, 1e-6 * std::fabs(ref.input_J) + 1e-9) << c.name;
      }
    }
  }
}

TEST(FmuCoSimulation, ForceEqualsTransientAtEveryCommunicationPointWith1msSteps) { force_equals_transient(1e-3); }

TEST(FmuCoSimulation, ForceEqualsTransientAtEveryCommunicationPointWith10msSteps) { force_equals_transient(1e-2); }

TEST(FmuCoSimulation, TwoInstancesWithDifferentOrificesInOneProcess) {
  const double h = 1e-2;
  const GridMotion m = paper_motion(1.0, h);
  for (const int version : {3, 2}) {
    const Archive& a = default_fmu(version);
    const auto small = open(version, a, "d1 = 3 mm");
    const auto large = open(version, a, "d1 = 5 mm");
    ASSERT_TRUE(small->ok() && large->ok());
    const unsigned d1 = a.refs.at("damper.orifice_diameter");
    ASSERT_EQ(small->set_real(d1, 3e-3), 0);
    ASSERT_EQ(large->set_real(d1, 5e-3), 0);
    initialise(*small, a, m);
    initialise(*large, a, m);
    std::vector<Point> s{read_point(*small, a)};
    std::vector<Point> l{read_point(*large, a)};
    for (std::size_t k = 0; k + 1 < m.t.size(); ++k) {  // interleaved, step by step
      s.push_back(advance(*small, a, m, k));
      l.push_back(advance(*large, a, m, k));
    }
    const Reference ref3 = transient_reference(m, h, "--set damper.orifice_diameter=\"3 mm\"", "two3");
    const Reference ref5 = transient_reference(m, h, "--set damper.orifice_diameter=\"5 mm\"", "two5");
    EXPECT_LE(max_relative_error(s, ref3), 1e-6) << "FMI " << version;
    EXPECT_LE(max_relative_error(l, ref5), 1e-6) << "FMI " << version;
    // And the two differ (each instance kept its own orifice).
    EXPECT_GT(std::fabs(s.back().E_damping - l.back().E_damping), 0.05 * l.back().E_damping);
  }
}

TEST(FmuCoSimulation, StateSavedAtOneSecondReproducesTheContinuationBitForBit) {
  const double h = 1e-3;
  const GridMotion m = paper_motion(0.5, h);
  const std::size_t k1 = 1000;  // t = 1 s
  ASSERT_DOUBLE_EQ(m.t[k1], 1.0);
  for (const int version : {3, 2}) {
    const Archive& a = default_fmu(version);
    const auto d = open(version, a, "state");
    initialise(*d, a, m);
    for (std::size_t k = 0; k < k1; ++k) advance(*d, a, m, k);
    ASSERT_EQ(d->get_state(), 0) << joined(d->log);
    std::vector<char> bytes;
    ASSERT_EQ(d->serialize(bytes), 0) << joined(d->log);
    const auto continuation = [&](Driver& x) {
      std::vector<Point> out;
      for (std::size_t k = k1; k + 1 < m.t.size(); ++k) out.push_back(advance(x, a, m, k));
      return out;
    };
    const std::vector<Point> first = continuation(*d);
    ASSERT_EQ(d->set_state(), 0) << joined(d->log);
    const std::vector<Point> again = continuation(*d);
    // A second instance, initialised, then given the serialized state.
    const auto other = open(version, a, "restored");
    initialise(*other, a, m);
    ASSERT_EQ(other->deserialize(bytes), 0) << joined(other->log);
    ASSERT_EQ(other->set_state(), 0) << joined(other->log);
    const std::vector<Point> restored = continuation(*other);
    ASSERT_EQ(first.size(), again.size());
    ASSERT_EQ(first.size(), restored.size());
    EXPECT_EQ(std::memcmp(first.data(), again.data(), first.size() * sizeof(Point)), 0) << "FMI " << version;
    EXPECT_EQ(std::memcmp(first.data(), restored.data(), first.size() * sizeof(Point)), 0) << "FMI " << version;
  }
}

TEST(FmuCoSimulation, ParameterOutsideItsRangeIsRejectedAtInitialisation) {
  for (const int version : {3, 2}) {
    const Archive& a = default_fmu(version);
    const auto d = open(version, a, "bad");
    ASSERT_EQ(d->set_real(a.refs.at("damper.orifice_diameter"), 0.1), 0);  // 100 mm: above 50 mm
    ASSERT_EQ(d->enter_initialization(0.0), 0);
    EXPECT_EQ(d->exit_initialization(), 3) << "fmi*Error";  // fmi2Error and fmi3Error are both 3
    const std::string log = joined(d->log);
    EXPECT_NE(log.find("damper.orifice_diameter"), std::string::npos) << log;
    EXPECT_NE(log.find("100 mm"), std::string::npos) << log;
    // A step after the refusal is an error too, never a crash.
    EXPECT_EQ(d->step(0.0, 1e-3), 3);
  }
}

// The independent importer (fmusim of the FMI project's Reference FMUs): its
// input CSV is the motion (interpolated linearly between rows: at the
// communication points its rows themselves), its outputs the FMU's.
TEST(FmuImporter, FmusimRunsTheFmuAndAgreesWithTransient) {
#ifdef ISUSIM_SANITIZE_BUILD
  GTEST_SKIP() << "fmusim is not instrumented: it cannot load the sanitizer build of the FMU";
#endif
  std::string fmusim;
  for (const std::string& candidate : {std::string(ISUSIM_SOURCE_DIR) + "/../shared/tools/fmusim/fmusim",
                                      std::string(ISUSIM_SOURCE_DIR) + "/../../shared/tools/fmusim/fmusim"}) {
    if (fs::is_regular_file(candidate)) fmusim = fs::canonical(candidate).string();
  }
  if (fmusim.empty()) GTEST_SKIP() << "no ../shared/tools/fmusim here: the independent importer is not run";
  const double h = 1e-3;
  const GridMotion m = paper_motion(1.0, h);
  const Reference ref = transient_reference(m, h, "", "fmusim");
  for (const int version : {3, 2}) {
    const fs::path dir = fresh_dir(fmt::format("fmusim{}", version));
    ASSERT_EQ(run(fmt::format("{} fmu --fmi {} -o {} > /dev/null", ISUSIM_BINARY, version, shell_arg(dir / "isu.fmu"))), 0);
    std::string csv = "time,W_D,W_D_dot\n";
    for (std::size_t k = 0; k < m.t.size(); ++k) csv += fmt::format("{:.17g},{:.17g},{:.17g}\n", m.t[k], m.W[k], m.v[k]);
    write_text(dir / "inputs.csv", csv);
    const std::string cmd = fmt::format(
        "{} --interface-type cs --start-time 0 --stop-time {:.17g} --output-interval {:.17g} --input-file {} "
        "--output-file {} --output-variable F_w {} > {} 2>&1",
        fmusim, m.t.back(), h, shell_arg(dir / "inputs.csv"), shell_arg(dir / "outputs.csv"), shell_arg(dir / "isu.fmu"),
        shell_arg(dir / "fmusim.log"));
    ASSERT_EQ(run(cmd), 0) << cmd << "\n" << read_text(dir / "fmusim.log");
    std::istringstream lines(read_text(dir / "outputs.csv"));
    std::string line;
    std::getline(lines, line);
    std::vector<Point> out;
    while (std::getline(lines, line)) {
      Point p;
      p.F_w = std::stod(line.substr(line.find(',') + 1));
      out.push_back(p);
    }
    const double error = max_relative_error(out, ref);
    std::cout << fmt::format("fmusim, FMI {}: max |F_w - transient| / |F_w| = {:.3g} over {} points\n", version,
                             error, out.size());
    EXPECT_LE(error, 1e-6) << "FMI " << version;

    // A parameter outside its range: fmusim sees the error (exit status 3) and the log names the key.
    const std::string bad = fmt::format(
        "{} --interface-type cs --stop-time 0.01 --output-interval 0.001 --start-value damper.orifice_diameter 0.1 "
        "--logging-on --log-file {} --output-file {} {} > /dev/null 2>&1",
        fmusim, shell_arg(dir / "bad.log"), shell_arg(dir / "bad.csv"), shell_arg(dir / "isu.fmu"));
    EXPECT_EQ(run(bad), 3) << bad;
    const std::string log = read_text(dir / "bad.log");
    EXPECT_NE(log.find("damper.orifice_diameter"), std::string::npos) << log;
  }
}
