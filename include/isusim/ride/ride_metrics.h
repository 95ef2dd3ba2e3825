// Ride metrics of a seated occupant (docs/model.md §13): what the ride studies
// report from the vertical acceleration at the driver's seat, each a pure
// function of a time series sampled every dt_s.
//
//   - absorbed power (Pradko and Lee): the acceleration in ft/s^2 through
//     H(s) = 14.5 s (s + 44) / ((s + 63)(s^2 + 24 s + 750)), the time average
//     of the output squared, in W;
//   - ISO 2631-1 frequency-weighted acceleration (Wk vertical, Wd horizontal:
//     the band-limiting high- and low-pass, the acceleration-velocity
//     transition and, for Wk, the upward step, with the standard's
//     parameters), its RMS and its vibration dose value VDV;
//   - the peak of the acceleration after a low-pass (4th-order Butterworth at
//     30 Hz by default: the Army's half-round criterion, 2.5 g);
//   - RMS.
//
// The filters are the standard's analogue transfer functions applied in the
// frequency domain: the record, padded with zeros long enough for the
// slowest pole of the filter to decay (e^-40), is transformed, multiplied by
// H(j 2 pi f_k) at every DFT frequency f_k below the Nyquist frequency (the
// complex conjugate above it), and transformed back. The gain and phase are
// then exactly the analogue ones at every frequency the sampling resolves,
// whatever the step: a bilinear (Tustin) IIR would be up to 0.58 % off in
// absorbed power from 0.5 to 30 Hz at 1 kHz, and 2.3 % at 500 Hz
// (docs/model.md §13). The
// filter starts at rest at the first sample, as an instrument switched on.
#pragma once

#include <complex>
#include <cstddef>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

namespace isusim::ride {

/// ISO 2631-1 frequency weightings provided here.
enum class Weighting {
  Wk,  ///< vertical (z) acceleration, seated, standing, recumbent: health, comfort, perception
  Wd,  ///< horizontal (x, y) acceleration
};

/// "Wk" or "Wd" (as written, or lower case). @throws InputError naming `option`.
Weighting parse_weighting(std::string_view text, std::string_view option = "weighting");
std::string_view weighting_name(Weighting w);

/// The parameters of ISO 2631-1 Annex A (as ISO 8041-1:2017 Table 3), Hz: f1, Q1 and
/// f2, Q2 of the band limits (Q = 1/sqrt 2), f3, f4, Q4 of the
/// acceleration-velocity transition, f5, Q5, f6, Q6 of the upward step (Wk
/// only), and the gain K (1 for both).
struct WeightingParameters {
  double f1_Hz, Q1, f2_Hz, Q2, f3_Hz, f4_Hz, Q4;
  bool upward_step;
  double f5_Hz, Q5, f6_Hz, Q6;
  double K;
};
WeightingParameters weighting_parameters(Weighting w);

/// The analogue weighting H(j 2 pi f) (dimensionless):
///   high-pass  s^2 / (s^2 + w1 s / Q1 + w1^2),   low-pass  w2^2 / (s^2 + w2 s / Q2 + w2^2),
///   transition (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2),
///   step       (w5 / w6)^2 (1 + s / (Q5 w5) + s^2 / w5^2) / (1 + s / (Q6 w6) + s^2 / w6^2),
/// times K, w_i = 2 pi f_i.
std::complex<double> weighting_response(Weighting w, double f_Hz);

/// The Pradko–Lee absorbed-power filter H(j 2 pi f): input ft/s^2, output sqrt(W).
std::complex<double> absorbed_power_response(double f_Hz);

/// A Butterworth low-pass of `order` (1 to 8) with its -3 dB frequency at cutoff_Hz.
std::complex<double> butterworth_lowpass_response(double f_Hz, double cutoff_Hz, int order);

/// x filtered by the analogue H (as above). `slowest_decay_1_s` is the
/// smallest decay rate -Re(pole) of H, which sets the padding (40 / rate).
/// @throws InputError on an empty or non-finite series or a bad step.
std::vector<double> filter_analogue(std::span<const double> x, double dt_s,
                                    const std::function<std::complex<double>(double)>& H, double slowest_decay_1_s,
                                    std::string_view name = "a_m_s2");

/// The frequency-weighted acceleration a_w(t), m/s^2.
std::vector<double> weighted_acceleration(std::span<const double> a_m_s2, double dt_s, Weighting w);

/// sqrt(mean a_w^2) over the whole record, m/s^2 (ISO 2631-1's weighted RMS).
double weighted_rms_m_s2(std::span<const double> a_m_s2, double dt_s, Weighting w = Weighting::Wk);

/// (sum a_w^4 dt)^(1/4) over the whole record, m/s^1.75 (ISO 2631-1's vibration dose value).
double vdv_m_s175(std::span<const double> a_m_s2, double dt_s, Weighting w = Weighting::Wk);

/// The absorbed-power filter's output y(t) (sqrt(W)); the input in m/s^2 is converted to ft/s^2.
std::vector<double> absorbed_power_output(std::span<const double> a_m_s2, double dt_s);

/// mean y^2 over the record, W.
double absorbed_power_W(std::span<const double> a_m_s2, double dt_s);

/// max |a_lp| after the Butterworth low-pass, m/s^2.
double peak_lowpassed_m_s2(std::span<const double> a_m_s2, double dt_s, double cutoff_Hz = 30.0, int order = 4);

/// sqrt(mean x^2). @throws InputError on an empty or non-finite series.
double rms(std::span<const double> x, std::string_view name = "x");

/// 1 ft in m: the absorbed-power filter takes ft/s^2.
inline constexpr double kFoot_m = 0.3048;

}  // namespace isusim::ride
