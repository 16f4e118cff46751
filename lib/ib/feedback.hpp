// Goldstein feedback forcing of a flexible body (Goldstein, Handler & Sirovich
// 1993, J. Comput. Phys. 105, 354-366, doi:10.1006/jcph.1993.1081), in the
// convention of Huang et al. (2007): F is the force per unit length the body
// exerts on the fluid,
//     F = beta1 int_0^t (U_ib - X_t) dt' + beta2 (U_ib - X_t),   beta1, beta2 < 0,
// so that -F acts on the body and eps F is spread to the fluid (eps = rho_1 /
// (rho_f L), MODEL.md section 3). A fluid faster than the body gives F < 0: it
// slows the fluid and pulls the body along.
#pragma once

#include <vector>

namespace rf {

struct FeedbackGains {
  double beta1 = -10.0;   // on the integral of the slip
  double beta2 = -100.0;  // on the slip
};

// The slip term acts on the body implicitly (Filament::Predict relaxes X_t^{n+1}
// towards U_ib at the rate -beta2), the integral term explicitly. After the
// body's step: F = beta1 I^n + beta2 (U_ib - X_t^{n+1}) (the force that acted),
// then I^{n+1} = I^n + dt (U_ib - X_t^{n+1}). U_ib, X_t: 2n interleaved.
void UpdateFeedback(const FeedbackGains &g, double dt, const double *U_ib, const std::vector<double> &X_t,
                    std::vector<double> *integral, std::vector<double> *F);

// The slip |U_ib - X_t| of one filament of n points with quadrature weights w:
// its largest value, its value at the free end (the last point, where the tip
// spring's point force acts), and sum w |.|^2 (for an RMS over several flaps);
// over several flaps, also where the largest value lies: the flap's number
// (the order of the Add calls, from 0) and the point's arclength s in [0, 1].
struct SlipStats {
  double max = 0, tip = 0, sum_sq = 0, weight = 0;
  int max_body = -1;
  double max_s = 0;
  void Add(const double *U_ib, const std::vector<double> &X_t, const std::vector<double> &w);
  double Rms() const;

 private:
  int bodies_ = 0;
};

}  // namespace rf
