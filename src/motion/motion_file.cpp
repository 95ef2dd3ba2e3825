#include "isusim/motion/motion_file.h"

// Boost 1.74's pchip.hpp calls isnan unqualified: <math.h> declares it globally.
#include <math.h>  // NOLINT(modernize-deprecated-headers)

#include <algorithm>
#include <boost/math/interpolators/pchip.hpp>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "isusim/core/error.h"
#include "isusim/io/series_csv.h"

namespace isusim {

MotionTable parse_motion_csv(std::string_view text, std::string_view source) {
  Series s = parse_series_csv(text, source, SeriesColumn{"t_s", "s", "time in s"},
                              SeriesColumn{"W_D_m", "m", "wheel displacement from SP in m"},
                              SeriesRules{kMinMotionRows, "the velocity is the derivative of a piecewise cubic through them"});
  return MotionTable{std::move(s.source), std::move(s.x), std::move(s.y), std::move(s.line)};
}

MotionTable read_motion_file(const std::string& path) {
  const std::string source = "motion.file = " + path;
  return parse_motion_csv(read_series_text(path, source), source);
}

struct TabulatedMotion::Spline {
  boost::math::interpolators::pchip<std::vector<double>> pchip;
};

TabulatedMotion::TabulatedMotion(MotionTable table, MotionInterpolation interpolation)
    : table_(std::move(table)), interpolation_(interpolation) {
  const auto& t = table_.t_s;
  if (t.size() < kMinMotionRows || t.size() != table_.W_D_m.size()) {
    throw InputError(fmt::format("{}: {} row(s); at least {} are needed", table_.source, t.size(), kMinMotionRows));
  }
  min_interval_s_ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1]) || !std::isfinite(t[i]) || !std::isfinite(table_.W_D_m[i])) {
      throw InputError(fmt::format("{}: row {}: the times must increase and every value be finite", table_.source,
                                   i + 1));
    }
    min_interval_s_ = std::min(min_interval_s_, t[i] - t[i - 1]);
  }
  if (interpolation_ == MotionInterpolation::linear) {
    const auto& W = table_.W_D_m;
    for (std::size_t i = 0; i + 1 < t.size(); ++i) slope_m_s_.push_back((W[i + 1] - W[i]) / (t[i + 1] - t[i]));
    return;
  }
  std::vector<double> x = t;
  std::vector<double> y = table_.W_D_m;
  try {
    spline_ = std::make_unique<const Spline>(Spline{{std::move(x), std::move(y)}});
  } catch (const std::domain_error& e) {
    throw InputError(fmt::format("{}: {}", table_.source, e.what()));
  }
}

TabulatedMotion::~TabulatedMotion() = default;

std::size_t TabulatedMotion::interval_of(double t) const {
  const auto& ts = table_.t_s;
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  const auto i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - ts.begin() - 1, 0));
  return std::min(i, ts.size() - 2);
}

WheelState TabulatedMotion::at(double t) const { return at_on_piece(t, t); }

WheelState TabulatedMotion::at_on_piece(double t, double piece_s) const {
  const double tc = std::clamp(t, start_s(), end_s());
  if (interpolation_ == MotionInterpolation::linear) {
    const std::size_t i = interval_of(piece_s);
    return WheelState{table_.W_D_m[i] + slope_m_s_[i] * (tc - table_.t_s[i]), slope_m_s_[i]};
  }
  return WheelState{spline_->pchip(tc), spline_->pchip.prime(tc)};
}

std::optional<double> TabulatedMotion::next_kink_s(double t) const {
  if (interpolation_ != MotionInterpolation::linear) return std::nullopt;
  const auto& ts = table_.t_s;
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  if (it == ts.end()) return std::nullopt;
  return *it;
}

}  // namespace isusim
