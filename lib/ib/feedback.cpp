#include "ib/feedback.hpp"

#include <cmath>

namespace rf {

void UpdateFeedback(const FeedbackGains &g, double dt, const double *U_ib, const std::vector<double> &X_t,
                    std::vector<double> *integral, std::vector<double> *F) {
  for (size_t m = 0; m < X_t.size(); ++m) {
    const double slip = U_ib[m] - X_t[m];
    (*F)[m] = g.beta1 * (*integral)[m] + g.beta2 * slip;
    (*integral)[m] += dt * slip;
  }
}

void SlipStats::Add(const double *U_ib, const std::vector<double> &X_t, const std::vector<double> &w) {
  const size_t n = X_t.size() / 2;
  for (size_t k = 0; k < n; ++k) {
    const double s = std::hypot(U_ib[2 * k] - X_t[2 * k], U_ib[2 * k + 1] - X_t[2 * k + 1]);
    const double m = std::fmax(max, s);  // a NaN slip is passed over, as before
    if (m != max || max_body < 0) {
      max = m;
      max_body = bodies_;
      max_s = n > 1 ? (double)k / (double)(n - 1) : 0.0;
    }
    if (k + 1 == n) tip = std::fmax(tip, s);
    sum_sq += w[k] * s * s;
    weight += w[k];
  }
  ++bodies_;
}

double SlipStats::Rms() const { return weight > 0 ? std::sqrt(sum_sq / weight) : 0.0; }

}  // namespace rf
