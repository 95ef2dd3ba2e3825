// The study of `isusim terrain` and isusim.terrain(): a course's profile as
// the table "terrain" (x_m, z_m: its knots, so that the file reads back as the
// same profile) and a summary of its roughness (README, "isusim terrain").
#pragma once

#include "isusim/studies/studies.h"
#include "isusim/terrain/course.h"

namespace isusim {

/// Summary keys: course, kind, length_m, spacing_m, knots; seed (random
/// courses); iso8608_class (the class whose range holds gd_n0_m3, null for a
/// half-round or when the fit fails), gd_n0_m3, gd_n0_source, waviness,
/// n0_cycles_per_m, band_min_cycles_per_m, band_max_cycles_per_m (random: the
/// generated band; a file: the band of the fit); rms_m (about the mean),
/// mean_m, min_m, max_m, detrended_rms_m, detrend_length_m; psd_fit (random
/// and file courses: gd_n0_m3 and waviness fitted to the Welch estimate,
/// bands, lo/hi_cycles_per_m, segment_m; null if the course is too short);
/// halfround: height_m, run_up_m, obstacle_begin_m, obstacle_end_m; file: path, x_begin_m.
StudyResult terrain_study(const terrain::Course& c);

}  // namespace isusim
