// Direct forcing of a prescribed velocity at Lagrangian points (the wall).
//
// After the momentum predictor, the force F (per unit length) is chosen so that
// the interpolated predicted velocity matches the prescribed one,
//     J (u* + dt S F) = U_target,   i.e.   (J S) F = (U_target - J u*) / dt,
// and u* <- u* + dt S F (Uhlmann 2005, J. Comput. Phys. 209, 448-476,
// doi:10.1016/j.jcp.2005.03.017). J S is symmetric positive semi-definite;
// the system is solved by Richardson iteration preconditioned with its row sums
// r = J S 1 ("multi-direct forcing", Wang, Fan & Luo 2008, with the scaling
// that makes one iteration exact for a uniform target on a uniform body):
//     F += (U_target - J u*) / (dt r),   u* += dt S(dF),   repeated n times.
// Each iteration costs one interpolation (one MPI_Allreduce) and one spreading.
// The projection that follows changes u* by a gradient, so the slip after the
// step is measured separately (Simulation).
#pragma once

#include <vector>

#include "ib/transfer.hpp"

namespace rf {

class DirectForcing {
 public:
  DirectForcing() = default;
  DirectForcing(const DirectForcing &) = delete;
  DirectForcing &operator=(const DirectForcing &) = delete;
  ~DirectForcing();
  PetscErrorCode Create(const StaggeredGrid &g);

  // Drives the points [offset, offset + count) of T towards U_target (2 count).
  // On return u*, v* include the forcing, F (2 count) holds the total force per
  // unit length and residual the largest |U_target - J u*| before the last
  // correction.
  PetscErrorCode Apply(const IBTransfer &T, PetscInt offset, PetscInt count, const std::vector<double> &ds,
                       const std::vector<double> &U_target, double dt, PetscInt iterations, Vec ustar, Vec vstar,
                       std::vector<double> *F, double *residual);

 private:
  Vec fx_ = nullptr, fy_ = nullptr;
  std::vector<double> rowsum_, U_, dF_;
};

}  // namespace rf
