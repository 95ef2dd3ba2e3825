#include "isusim/vehicle/recoil.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "isusim/core/conventions.h"
#include "isusim/core/error.h"
#include "isusim/io/series_csv.h"

namespace isusim::vehicle {

RecoilTable parse_recoil_csv(std::string_view text, std::string_view source) {
  Series s = parse_series_csv(text, source, SeriesColumn{"t_s", "s", "time from the shot in s"},
                              SeriesColumn{"F_N", "N", "force along the barrel in N, positive rearward"},
                              SeriesRules{2, "the force is joined by straight lines between rows"});
  if (s.x.front() < 0.0) {
    throw InputError(fmt::format("{}: row 1 (line {}): t_s = {} s is before the shot; the history starts at t_s >= 0",
                                 source, s.line.front(), s.x.front()));
  }
  return RecoilTable{std::move(s.source), std::move(s.x), std::move(s.y), std::move(s.line)};
}

RecoilTable read_recoil_file(const std::string& path) {
  const std::string source = "firing.file = " + path;
  return parse_recoil_csv(read_series_text(path, source), source);
}

RecoilForce::RecoilForce(const FiringParams& f) : kind_(f.history) {
  if (kind_ == RecoilHistoryKind::file) {
    *this = RecoilForce(read_recoil_file(f.file));
    return;
  }
  impulse_N_s_ = f.impulse_N_s;
  duration_s_ = f.duration_s;
  end_s_ = f.duration_s;
  max_step_s_ = 0.1 * f.duration_s;
  peak_N_ = 0.5 * kPi * f.impulse_N_s / f.duration_s;
  source_ = "half-sine";
}

RecoilForce::RecoilForce(RecoilTable table) : kind_(RecoilHistoryKind::file), table_(std::move(table)) {
  const auto& t = table_.t_s;
  const auto& F = table_.F_N;
  if (t.size() < 2 || F.size() != t.size() || !(t.front() >= 0.0)) {
    throw InputError(fmt::format("{}: {} row(s); at least 2 are needed, from t_s >= 0", table_.source, t.size()));
  }
  max_step_s_ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(F[i]) || (i > 0 && !(t[i] > t[i - 1]))) {
      throw InputError(fmt::format("{}: row {}: the times must increase and every value be finite", table_.source,
                                   i + 1));
    }
    peak_N_ = std::max(peak_N_, std::fabs(F[i]));
    if (i > 0) {
      impulse_N_s_ += 0.5 * (F[i] + F[i - 1]) * (t[i] - t[i - 1]);
      max_step_s_ = std::min(max_step_s_, t[i] - t[i - 1]);
    }
  }
  end_s_ = t.back();
  source_ = table_.source;
}

double RecoilForce::at(double t) const {
  if (kind_ == RecoilHistoryKind::half_sine) {
    if (!(t >= 0.0 && t <= duration_s_)) return 0.0;
    // Half-sine of impulse J over T: F = (pi J / (2 T)) sin(pi t / T).
    return peak_N_ * std::sin(kPi * t / duration_s_);
  }
  const auto& ts = table_.t_s;
  if (!(t >= ts.front() && t <= ts.back())) return 0.0;
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  const std::size_t i = std::min(static_cast<std::size_t>(it - ts.begin()), ts.size() - 1);
  if (i == 0) return table_.F_N.front();
  const double w = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
  return table_.F_N[i - 1] + w * (table_.F_N[i] - table_.F_N[i - 1]);
}

}  // namespace isusim::vehicle
