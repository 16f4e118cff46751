// The fluid side of the feedback coupling of the flaps, implicit in the fluid
// velocity. The force density the flaps exert on the fluid is
//     f = S G,   G = eps [ beta1 I + beta2 (J u** - V) ],   u** = u* + dt S G,
// (per unit length, with eps = rho_1 / (rho_f L), V = X_t^{n+1} the flaps'
// velocity after their step, I the integrated slip). With the fluid velocity
// taken at the end of the forcing (J u**) instead of explicitly (J u*), the
// penalty does not limit dt however large |beta2| is: G solves
//     (I - dt eps beta2 J S) G = eps [ beta1 I + beta2 (J u* - V) ],
// by Richardson iteration preconditioned with the row sums of its matrix, as
// the wall's direct forcing (ib/direct_forcing.hpp), to a relative tolerance
// or a number of iterations. Each iteration: one spreading, one interpolation.
#pragma once

#include <vector>

#include "ib/transfer.hpp"

namespace rf {

class PenaltyForcing {
 public:
  PenaltyForcing() = default;
  PenaltyForcing(const PenaltyForcing &) = delete;
  PenaltyForcing &operator=(const PenaltyForcing &) = delete;
  ~PenaltyForcing();
  PetscErrorCode Create(const StaggeredGrid &g);

  // Points [0, N) of T (all flaps, concatenated): ds their weights, V their
  // velocity, I their integrated slip (2N each). On return u*, v* include the
  // force, G (2N) holds it and W (2N) = J u** the fluid velocity at the points.
  PetscErrorCode Apply(const IBTransfer &T, const std::vector<double> &ds, const std::vector<double> &V,
                       const std::vector<double> &I, double eps, double beta1, double beta2, double dt,
                       PetscInt max_iterations, double rtol, Vec ustar, Vec vstar, std::vector<double> *G,
                       std::vector<double> *W);
  PetscInt last_iterations = 0;
  double last_residual = 0;

 private:
  Vec fx_ = nullptr, fy_ = nullptr;
  std::vector<double> r_, c0_, dG_;
};

}  // namespace rf
