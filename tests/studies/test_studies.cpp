// The studies of the command line on the trust issues of a user: cavitation
// reported with where and when, the ride height under another load, and sweeps
// that refuse axes which would misreport their inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/core/error.h"
#include "isusim/quasistatic/cycle.h"
#include "isusim/studies/studies.h"
#include "isusim/unit/unit.h"

using namespace isusim;
using config::Config;

namespace {

Config with(const std::vector<std::string>& sets) {
  Config c = Config::defaults();
  for (const auto& s : sets) c.set(s);
  return c;
}

std::string sweep_error(const Config& base, const std::vector<std::string>& options) {
  std::vector<SweepAxis> axes;
  for (const auto& o : options) axes.push_back(parse_sweep_axis(o));
  try {
    (void)sweep_table(base, axes, 1);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A rebound fast enough that the damper drop exceeds the gas pressure: the oil
// would be in tension. The cycle says so, with the instant and the position,
// and the pressure there is the vapour pressure (evaluated again, through the
// instant's own path, at the reported onset).
TEST(Cavitation, ReportedWithWhereAndWhen) {
  const UnitModel m = make_unit(
      with({"gas.charge_pressure=10 MPa", "damper.orifice_diameter=3 mm", "motion.frequency=1 Hz"}).resolve());
  const CycleResult r = run_cycle(m);
  ASSERT_TRUE(r.summary.cavitation);
  EXPECT_LT(r.summary.pressure_min_Pa, 0.0);  // below zero absolute: not a liquid's state
  EXPECT_GT(r.summary.cavitation_duration_s, 0.0);
  EXPECT_LT(r.summary.cavitation_duration_s, 0.5);  // part of a rebound stroke
  // Onset in rebound (the damper drop is negative there).
  const Instant at = evaluate_instant(m, ValveState{}, r.summary.cavitation_time_s);
  EXPECT_LT(at.sample.W_D_dot_m_s, 0.0);
  EXPECT_NEAR(at.sample.W_D_m, r.summary.cavitation_wheel_displacement_m, 1e-3);
  // The pressure at the onset, from the samples around it, crosses the vapour pressure.
  double before = 0, after = 0;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    if (r.samples[i].t_s >= r.summary.cavitation_time_s) {
      before = r.samples[i - 1].p_Pa;
      after = r.samples[i].p_Pa;
      break;
    }
  }
  EXPECT_GE(before, m.params.hydraulics.vapour_pressure_Pa);
  EXPECT_LT(after, m.params.hydraulics.vapour_pressure_Pa);
}

TEST(Cavitation, AbsentOnThePapersCasesPresentAtTenHertz) {
  for (const char* f : {"motion.frequency=0.5 Hz", "motion.frequency=1.0 Hz"}) {
    const CycleResult r = run_cycle(make_unit(with({f}).resolve()), CycleOptions{false});
    EXPECT_FALSE(r.summary.cavitation) << f;
    EXPECT_GT(r.summary.pressure_min_Pa, 1e6) << f;  // the gas pressure carries the rebound
  }
  const StudyResult s = cycle_study(with({"motion.frequency=10 Hz"}).resolve(), false);
  EXPECT_TRUE(s.summary["cavitation"].get<bool>());
  EXPECT_LT(s.summary["wheel_force_min_N"].get<double>(), 0.0);  // the observation, now flagged
  EXPECT_TRUE(s.summary["cavitation_onset"].contains("time_s"));
}

// The ride height under the design load is SP; under another load it is where
// the settled (isothermal) force equals it: with n = 1 the static table's own
// force, interpolated there, equals the load.
TEST(StaticLoad, RideHeightCarriesTheLoad) {
  const UnitParams p = with({"gas.polytropic_exponent=1"}).resolve();
  EXPECT_NEAR(static_study(p, 11, 29400.0).summary["static_position_m"].get<double>(), 0.0, 1e-9);
  double last = -1.0;
  for (const double load : {27.5e3, 29.4e3, 35e3, 50e3}) {
    const StudyResult r = static_study(p, 4001, load);
    const double W = r.summary["static_position_m"].get<double>();
    EXPECT_GT(W, last);  // a heavier load sits lower on its wheel: the wheel further up
    last = W;
    const Table& t = r.tables.at("static");
    const std::size_t cW = t.column_index("W_D_m");
    const std::size_t cF = t.column_index("F_w_undamped_N");
    for (std::size_t i = 1; i < t.rows(); ++i) {
      const double W0 = std::get<double>(t.at(i - 1, cW));
      const double W1 = std::get<double>(t.at(i, cW));
      if (W0 <= W && W <= W1) {
        const double F0 = std::get<double>(t.at(i - 1, cF));
        const double F1 = std::get<double>(t.at(i, cF));
        EXPECT_NEAR(F0 + (F1 - F0) * (W - W0) / (W1 - W0), load, 1e-5 * load) << load;
      }
    }
  }
  EXPECT_THROW(static_study(p, 11, 500e3), InputError);
}

TEST(SweepAxes, RefusedWhenTheyWouldMisreportTheirInputs) {
  const Config base = Config::defaults();
  std::string m = sweep_error(base, {"damper.orifice_diameter=3 mm,4 mm", "damper.orifice_diameter=5 mm"});
  EXPECT_NE(m.find("damper.orifice_diameter"), std::string::npos) << m;
  EXPECT_NE(m.find("twice"), std::string::npos) << m;
  m = sweep_error(base, {"gas.static_load=25 kN,30 kN", "gas.charge_pressure=12 MPa,14 MPa"});
  EXPECT_NE(m.find("gas.static_load"), std::string::npos) << m;
  EXPECT_NE(m.find("gas.charge_pressure"), std::string::npos) << m;
  m = sweep_error(base, {"gas.process=adiabatic,isothermal"});
  EXPECT_NE(m.find("gas.process"), std::string::npos) << m;
  EXPECT_NE(m.find("gas.model"), std::string::npos) << m;
  // Allowed where an axis varies what the key depends on.
  EXPECT_EQ(sweep_error(base, {"gas.model=nitrogen", "gas.process=adiabatic,isothermal"}), "");
}

// A row records the values the case ran with: the solved charge pressure of a
// varied static load is the one make_unit solves.
TEST(SweepAxes, RowsRecordTheValuesUsed) {
  std::vector<SweepAxis> axes{parse_sweep_axis("gas.static_load=25 kN,35 kN")};
  const Table t = sweep_table(Config::defaults(), axes, 2);
  ASSERT_EQ(t.rows(), 2U);
  for (std::size_t r = 0; r < 2; ++r) {
    const double load = std::get<double>(t.at(r, t.column_index("gas.static_load_N")));
    Config c = Config::defaults();
    c.set("gas.static_load=" + std::to_string(load) + " N");
    EXPECT_NEAR(std::get<double>(t.at(r, t.column_index("charge_pressure_Pa"))),
                make_unit(c.resolve()).gas.charge_pressure_Pa, 1e-6);
    EXPECT_EQ(std::get<std::string>(t.at(r, t.column_index("cavitation"))), "false");
  }
}

// A chunk of a sweep (what a worker of the distributed sweep computes) is the
// same lines of sweep.csv as the whole sweep's table, however the cases are
// split: the identity behind a distributed sweep.csv equal to the local one,
// failed cases (rows with their reason, quoted where the reason has a comma)
// included.
TEST(SweepChunks, LinesEqualTheWholeSweepHoweverSplit) {
  const std::vector<SweepAxis> axes{parse_sweep_axis("spring.inner_diameter=31 mm,70 mm,40 mm"),
                                    parse_sweep_axis("motion.frequency=0.5 Hz:1 Hz:3")};
  const Table whole = sweep_table(Config::defaults(), axes, 2);
  ASSERT_EQ(whole.rows(), 9U);
  std::string expected;
  for (std::size_t r = 0; r < whole.rows(); ++r) expected += whole.csv_row(r) + "\n";
  for (const std::size_t size : {1U, 2U, 4U, 9U}) {
    std::string joined;
    std::size_t ok = 0;
    std::size_t failed = 0;
    std::vector<std::size_t> failed_cases;
    for (std::size_t first = 0; first < whole.rows(); first += size) {
      const SweepChunk c = sweep_chunk(Config::defaults(), axes, first, std::min(size, whole.rows() - first));
      joined += c.csv;
      ok += c.ok;
      failed += c.failed;
      for (const auto& f : c.failures) failed_cases.push_back(f.index);
    }
    EXPECT_EQ(joined, expected) << "chunks of " << size;
    EXPECT_EQ(ok, 6U);
    EXPECT_EQ(failed, 3U);
    EXPECT_EQ(failed_cases, (std::vector<std::size_t>{3, 4, 5}));  // inner diameter 70 mm: the middle axis value
  }
  const SweepChunk one = sweep_chunk(Config::defaults(), axes, 3, 1);
  ASSERT_EQ(one.failures.size(), 1U);
  EXPECT_NE(one.failures[0].reason.find("spring.inner_diameter = 70 mm"), std::string::npos) << one.failures[0].reason;
  // The same row of a single case, through the function the command line writes with.
  EXPECT_EQ(sweep_csv_line(sweep_case(Config::defaults(), axes, 3), sweep_columns(axes)) + "\n", one.csv);
}

TEST(SweepChunks, ARangeOutsideTheProductIsRefused) {
  const std::vector<SweepAxis> axes{parse_sweep_axis("motion.frequency=0.5 Hz,1 Hz")};
  EXPECT_EQ(sweep_chunk(Config::defaults(), axes, 2, 0).csv, "");
  EXPECT_THROW((void)sweep_chunk(Config::defaults(), axes, 1, 2), InputError);
  EXPECT_THROW((void)sweep_chunk(Config::defaults(), axes, 3, 0), InputError);
}
