#include "isusim/studies/terrain.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "isusim/core/fft.h"
#include "isusim/terrain/roughness.h"
#include "isusim/terrain/spectrum.h"

namespace isusim {
namespace {

using namespace terrain;

// The Welch segment: the power of two nearest above 100 m of profile (a bin
// width of 0.01 cycles/m or finer), or the longest that fits a shorter course.
std::size_t welch_segment(std::size_t samples, double spacing_m) {
  std::size_t segment = next_power_of_two(static_cast<std::size_t>(std::ceil(100.0 / spacing_m)));
  while (segment > samples && segment > 8) segment /= 2;
  return segment;
}

// The ISO 8608 fit of the course's Welch estimate over 0.05 to 2 cycles/m,
// inside what the segment and the sampling resolve; free waviness and w = 2.
struct Fits {
  std::optional<PsdFit> free;
  std::optional<PsdFit> w2;
  double segment_m = 0.0;
};

Fits psd_fits(const Profile& p, double spacing_m) {
  Fits f;
  const std::vector<double> z = resample(p, spacing_m);
  if (z.size() < 64) return f;
  const std::size_t segment = welch_segment(z.size(), spacing_m);
  f.segment_m = static_cast<double>(segment) * spacing_m;
  const PsdEstimate e = welch_psd(z, spacing_m, segment);
  const double lo = std::max(0.05, 4.0 / f.segment_m);        // four bins above zero at least
  const double hi = std::min(2.0, 0.4 / spacing_m);            // below 80 % of the Nyquist frequency
  f.free = fit_iso8608(e, lo, hi);
  f.w2 = fit_iso8608(e, lo, hi, 2.0);
  return f;
}

nlohmann::ordered_json class_json(std::optional<char> c) {
  return c ? nlohmann::ordered_json(std::string(1, *c)) : nlohmann::ordered_json(nullptr);
}

}  // namespace

StudyResult terrain_study(const Course& c) {
  const CourseOptions& o = c.options;
  const Profile& p = c.profile;
  StudyResult r;
  Table t({"x_m", "z_m"});
  t.reserve(p.knots());
  for (std::size_t i = 0; i < p.knots(); ++i) t.add_row({p.x_m()[i], p.z_m()[i]});
  r.tables.emplace("terrain", std::move(t));

  nlohmann::ordered_json& j = r.summary;
  j["course"] = c.spec.text;
  j["kind"] = std::string(course_kind_name(c.spec.kind));
  j["length_m"] = c.length_m;
  j["spacing_m"] = o.spacing_m;
  j["knots"] = p.knots();
  const bool random = c.spectrum.has_value();
  if (random) j["seed"] = o.seed;

  const ElevationStats st = elevation_stats(p, o.spacing_m);
  const bool fit_wanted = c.spec.kind != CourseKind::halfround;
  const Fits fits = fit_wanted ? psd_fits(p, o.spacing_m) : Fits{};
  j["n0_cycles_per_m"] = kIsoReferenceFrequency_cycles_per_m;
  if (random) {
    j["iso8608_class"] = class_json(iso8608_class_of(c.spectrum->gd_n0_m3));
    j["gd_n0_m3"] = c.spectrum->gd_n0_m3;
    j["gd_n0_source"] = c.spec.kind == CourseKind::iso8608 ? "class mean (ISO 8608)"
                                                            : "scaled to the detrended RMS elevation";
    j["waviness"] = c.spectrum->waviness;
    j["band_min_cycles_per_m"] = c.spectrum->band_min_cycles_per_m;
    j["band_max_cycles_per_m"] = c.spectrum->band_max_cycles_per_m;
  } else if (c.spec.kind == CourseKind::file && fits.w2) {
    j["iso8608_class"] = class_json(iso8608_class_of(fits.w2->gd_n0_m3));
    j["gd_n0_m3"] = fits.w2->gd_n0_m3;
    j["gd_n0_source"] = "fitted to the Welch PSD with w = 2";
    j["waviness"] = 2.0;
    j["band_min_cycles_per_m"] = fits.w2->lo_cycles_per_m;
    j["band_max_cycles_per_m"] = fits.w2->hi_cycles_per_m;
  } else {
    j["iso8608_class"] = nullptr;
    j["gd_n0_m3"] = nullptr;
    j["gd_n0_source"] = c.spec.kind == CourseKind::halfround ? "none (a discrete obstacle)"
                                                              : "none (the profile is too short for a PSD fit)";
  }
  j["rms_m"] = st.rms_m;
  j["mean_m"] = st.mean_m;
  j["min_m"] = st.min_m;
  j["max_m"] = st.max_m;
  j["detrend_length_m"] = o.detrend_length_m;
  if (c.length_m >= o.detrend_length_m + o.spacing_m) {
    j["detrended_rms_m"] = detrended_rms_m(p, o.detrend_length_m, o.spacing_m);
  } else {
    j["detrended_rms_m"] = nullptr;
  }
  if (fit_wanted) {
    if (fits.free) {
      j["psd_fit"] = {{"gd_n0_m3", fits.free->gd_n0_m3},
                      {"waviness", fits.free->waviness},
                      {"gd_n0_w2_m3", fits.w2->gd_n0_m3},
                      {"bands", fits.free->bands},
                      {"lo_cycles_per_m", fits.free->lo_cycles_per_m},
                      {"hi_cycles_per_m", fits.free->hi_cycles_per_m},
                      {"segment_m", fits.segment_m}};
    } else {
      j["psd_fit"] = nullptr;
    }
  }
  if (c.spec.kind == CourseKind::halfround) {
    j["height_m"] = c.spec.value_m;
    j["run_up_m"] = o.run_up_m;
    j["obstacle_begin_m"] = c.obstacle_begin_m;
    j["obstacle_end_m"] = c.obstacle_end_m;
  }
  if (c.spec.kind == CourseKind::file) {
    j["path"] = c.spec.path;
    j["x_begin_m"] = p.x_begin_m();
  }
  return r;
}

}  // namespace isusim
