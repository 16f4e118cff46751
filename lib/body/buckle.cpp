#include "body/buckle.hpp"

#include <cmath>

namespace rf {

double Buckle::ChordFormula(double H) {
  const double c = 3.0 / 7.0;
  return (c * c + H * H) / (2.0 * H);
}

double Buckle::RadiusFor(double H) {
  const double heights[] = {1.0 / 24, 1.0 / 12, 1.0 / 8, 1.0 / 6};
  const double radii[] = {2.225, 1.144, 0.797, 0.634};
  for (int k = 0; k < 4; ++k)
    if (std::fabs(H - heights[k]) < 1e-9) return radii[k];
  return ChordFormula(H);
}

PetscErrorCode Buckle::Make(MPI_Comm comm, double H, double r0, double fillet_ratio, Buckle *b) {
  PetscFunctionBeginUser;
  PetscCheck(H >= 0, comm, kErrInput, "-buckle_height must be >= 0 (0 is the flat wall; got %g)", H);
  PetscCheck(fillet_ratio > 0, comm, kErrInput, "-buckle_fillet_ratio must be positive (got %g)", fillet_ratio);
  PetscCheck(r0 >= 0, comm, kErrInput, "-buckle_radius must be >= 0 (0: from the height; got %g)", r0);
  *b = Buckle();
  if (H == 0) PetscFunctionReturn(PETSC_SUCCESS);
  b->H = H;
  b->R0 = r0 > 0 ? r0 : RadiusFor(H);
  PetscCheck(H < b->R0, comm, kErrInput,
             "-buckle_height %g is not below the arc radius %g: the buckle would be more than a half circle "
             "(with the chord formula this happens for H >= 3/7)",
             H, b->R0);
  b->Rf = fillet_ratio * b->R0;
  const double s = b->R0 + b->Rf;
  b->xi_f = std::sqrt(s * s - (s - H) * (s - H));
  b->xi_t = b->R0 * b->xi_f / s;
  PetscFunctionReturn(PETSC_SUCCESS);
}

double Buckle::Height(double xi) const {
  if (H == 0) return 0;
  const double a = std::fabs(xi);
  if (a >= xi_f) return 0;
  if (a >= xi_t) {
    const double d = a - xi_f;
    return Rf - std::sqrt(std::fmax(0.0, Rf * Rf - d * d));
  }
  return H - R0 + std::sqrt(R0 * R0 - xi * xi);
}

double Buckle::Slope(double xi) const {
  if (H == 0) return 0;
  const double a = std::fabs(xi), sg = xi < 0 ? -1.0 : 1.0;
  if (a >= xi_f) return 0;
  if (a >= xi_t) {
    const double d = a - xi_f;  // <= 0
    return sg * d / std::sqrt(std::fmax(1e-300, Rf * Rf - d * d));
  }
  return -xi / std::sqrt(R0 * R0 - xi * xi);
}

}  // namespace rf
