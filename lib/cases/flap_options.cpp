#include "cases/flap_options.hpp"

namespace rf {

PetscErrorCode FlapOptions::SetFromOptions(MPI_Comm comm, double gamma_default, Eigen::Vector2d gravity_default) {
  PetscFunctionBeginUser;
  gamma = gamma_default;
  gravity = gravity_default;
  PetscReal g[2] = {gravity[0], gravity[1]};
  PetscInt ng = 2;
  PetscBool gset = PETSC_FALSE;
  PetscOptionsBegin(comm, nullptr, "Flaps (filaments)", nullptr);
  PetscBool pset = PETSC_FALSE;
  PetscCall(PetscOptionsInt("-flap_points",
                            "Lagrangian points per flap (retina case with the wall as the boundary: default 30 times "
                            "-grid_refine + 1, ds about 2 dx)",
                            "docs/OPTIONS.md", points, &points, &pset));
  points_set = pset;
  if (gamma_default > 0)
    PetscCall(PetscOptionsReal("-flap_gamma", "Bending stiffness gamma in the paper's scaling", "docs/OPTIONS.md", gamma, &gamma,
                               nullptr));
  PetscCall(PetscOptionsRealArray("-gravity", "Gravity gx,gy acting on the flaps (verification cases)", "docs/OPTIONS.md", g, &ng,
                                  &gset));
  PetscCall(PetscOptionsReal("-flap_damping", "Damping: acceleration -c X_t on the flaps (verification cases)", "docs/OPTIONS.md",
                             damping, &damping, nullptr));
  PetscCall(PetscOptionsReal("-flap_bending_damping",
                             "Kelvin-Voigt damping eta of the bending moment (eta X_sst; paper's scaling, 0: none)",
                             "docs/OPTIONS.md", bending_damping, &bending_damping, nullptr));
  PetscCall(PetscOptionsReal("-flap_length_error_max", "A larger max |X_s.X_s - 1| stops the run as diverging",
                             "docs/OPTIONS.md", length_error_max, &length_error_max, nullptr));
  PetscOptionsEnd();
  PetscCheck(!gset || ng == 2, comm, kErrInput, "-gravity needs two numbers gx,gy (got %d)", (int)ng);
  gravity = Eigen::Vector2d(g[0], g[1]);
  PetscCheck(points >= 10, comm, kErrInput, "-flap_points must be >= 10 (got %" PetscInt_FMT ")", points);
  PetscCheck(points <= 100000, comm, kErrInput, "-flap_points %" PetscInt_FMT " is unreasonably large", points);
  PetscCheck(gamma_default == 0 || gamma > 0, comm, kErrInput, "-flap_gamma must be positive (got %g)", gamma);
  PetscCheck(damping >= 0, comm, kErrInput, "-flap_damping must be >= 0 (got %g)", damping);
  PetscCheck(bending_damping >= 0, comm, kErrInput, "-flap_bending_damping must be >= 0 (got %g)", bending_damping);
  PetscCheck(length_error_max > 0, comm, kErrInput, "-flap_length_error_max must be positive");
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
