// The scleral buckle: a bump of the eye wall (MODEL.md section 5).
//
// In coordinates relative to its centre (xi = x - x_c, height b above the flat
// wall) the bump is a circular arc of radius R0 whose top is at height H, joined
// to the flat wall on each side by a concave fillet arc of radius Rf = f R0
// (f = 5/16), tangent to the main arc and to the flat wall:
//     main arc:  b = H - R0 + sqrt(R0^2 - xi^2),               |xi| <= xi_t,
//     fillet:    b = Rf - sqrt(Rf^2 - (|xi| - xi_f)^2),          xi_t <= |xi| <= xi_f,
//     flat:      b = 0,                                          |xi| >= xi_f,
// with the fillet centre at (xi_f, Rf), |C_main C_fillet| = R0 + Rf, so
//     xi_f = sqrt((R0 + Rf)^2 - (R0 + Rf - H)^2),   xi_t = R0 xi_f / (R0 + Rf).
// R0: Table 1 of the paper for H = L/24, L/12, L/8, L/6 (2.225, 1.144, 0.797,
// 0.634 L); for any other H the chord formula R0 = (c^2 + H^2) / (2H), c = 3/7,
// which reproduces the table to three digits. The bump is then about L long.
#pragma once

#include "core/petsc_util.hpp"

namespace rf {

struct Buckle {
  double H = 0;          // height (0: flat wall)
  double R0 = 0, Rf = 0; // main and fillet radii
  double xi_t = 0;       // |xi| of the arc-fillet joins
  double xi_f = 0;       // half length of the bump (fillet meets the flat wall)

  // R0 of Table 1 for the paper's heights, the chord formula otherwise.
  static double RadiusFor(double H);
  static double ChordFormula(double H);
  // Builds the shape; r0 = 0 selects RadiusFor(H). Input errors for a shape that
  // cannot be built (H < 0, an arc larger than a half circle, fillet_ratio <= 0).
  static PetscErrorCode Make(MPI_Comm comm, double H, double r0, double fillet_ratio, Buckle *b);

  double Height(double xi) const;  // b(xi)
  double Slope(double xi) const;   // db/dxi
  double Length() const { return 2 * xi_f; }
};

}  // namespace rf
