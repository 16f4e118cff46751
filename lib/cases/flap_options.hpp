// Options shared by the cases with flaps (-flap_*, -gravity, -coupling_*).
#pragma once

#include <Eigen/Dense>

#include "core/petsc_util.hpp"

namespace rf {

struct FlapOptions {
  PetscInt points = 120;            // -flap_points
  bool points_set = false;          // whether -flap_points was given
  double gamma = 0;                 // -flap_gamma (structure-only cases: the stiffness itself)
  Eigen::Vector2d gravity{0, 0};    // -gravity gx,gy
  double damping = 0;               // -flap_damping
  double bending_damping = 0;       // -flap_bending_damping
  double length_error_max = 1e-3;   // -flap_length_error_max
  // Reads the options; gamma_default is the structure-only case's default
  // stiffness (0: the case reads -flap_gamma elsewhere, with the physical parameters).
  PetscErrorCode SetFromOptions(MPI_Comm comm, double gamma_default, Eigen::Vector2d gravity_default);
};

}  // namespace rf
