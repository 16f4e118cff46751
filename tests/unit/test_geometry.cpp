// The wall and its buckle (MODEL.md section 5) and the derived parameters
// (MODEL.md section 2):
//  * Table 1's R0 reproduced to three digits by the chord formula;
//  * the buckle's length about L; height H at the top; continuous height and
//    slope at the arc-fillet and fillet-wall joins;
//  * the wall's points on the curve, evenly spaced in arc length, about dx apart;
//  * the wall height function at sample points, moving with the wall;
//  * Re, T, A/L, d, U, gamma, eps for 8, 12 and 15 degrees as in MODEL.md's table;
//  * impossible buckles are input errors.
#include <cmath>

#include "body/wall.hpp"
#include "testing.hpp"

using namespace rf;

static PetscErrorCode TestGeometry() {
  PetscFunctionBeginUser;
  const double H[] = {1.0 / 24, 1.0 / 12, 1.0 / 8, 1.0 / 6};
  const double R0[] = {2.225, 1.144, 0.797, 0.634};
  for (int k = 0; k < 4; ++k) {
    const double f = Buckle::ChordFormula(H[k]);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "H = L/%g: chord formula R0 = %.5f, Table 1 %.3f\n", 1 / H[k], f, R0[k]));
    RF_CHECK_NEAR(std::round(f * 1000) / 1000, R0[k], 1e-12);  // three digits
    RF_CHECK(Buckle::RadiusFor(H[k]) == R0[k]);
    Buckle b;
    PetscCall(Buckle::Make(PETSC_COMM_WORLD, H[k], 0, 5.0 / 16, &b));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "   length %.4f, joins at |xi| = %.4f and %.4f\n", b.Length(), b.xi_t, b.xi_f));
    RF_CHECK_NEAR(b.Length(), 1.0, 0.02);
    RF_CHECK_NEAR(b.Height(0), H[k], 1e-14);
    RF_CHECK_NEAR(b.Rf, 5.0 / 16 * R0[k], 1e-14);
    const double e = 1e-9;
    for (double j : {b.xi_t, b.xi_f, -b.xi_t, -b.xi_f}) {
      RF_CHECK_NEAR(b.Height(j - e), b.Height(j + e), 1e-8);
      RF_CHECK_NEAR(b.Slope(j - e), b.Slope(j + e), 1e-6);
    }
    RF_CHECK_NEAR(b.Slope(b.xi_f - e), 0.0, 1e-6);
    RF_CHECK(b.Height(b.xi_f + 0.01) == 0.0);
    // Slope against a centred difference of the height, inside each piece.
    for (double xi : {0.1 * b.xi_t, 0.9 * b.xi_t, 0.5 * (b.xi_t + b.xi_f), -0.5 * (b.xi_t + b.xi_f)}) {
      const double fd = (b.Height(xi + 1e-6) - b.Height(xi - 1e-6)) / 2e-6;
      RF_CHECK_NEAR(b.Slope(xi), fd, 1e-6);
    }
    RF_CHECK(b.Height(0.3) < b.Height(0.1));  // decreasing away from the top
  }
  // Wall points and the height function, with the H = L/12 buckle.
  GridSpec spec;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  PhysicalParameters phys;
  PetscCall(phys.Derive(PETSC_COMM_WORLD));
  WallOptions wo;
  wo.buckle_height = 1.0 / 12;
  Wall w;
  PetscCall(w.Create(PETSC_COMM_WORLD, wo, phys, g, 2.0));
  const PetscInt n = w.Points();
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "wall: %d points, ds = %.6f (dx = %.6f), arc length %.6f\n", (int)n, w.ds[0],
                        (double)g.dx, w.arc_length));
  RF_CHECK_NEAR(w.ds[0], g.dx, 0.01 * g.dx);
  RF_CHECK(w.arc_length > g.lx);
  double worst_spacing = 0, worst_on_curve = 0;
  for (PetscInt k = 0; k < n; ++k) {
    const PetscInt k1 = (k + 1) % n;
    double dxk = w.X0[2 * k1] - w.X0[2 * k];
    if (k1 == 0) dxk += g.lx;
    const double dyk = w.X0[2 * k1 + 1] - w.X0[2 * k + 1];
    worst_spacing = std::fmax(worst_spacing, std::fabs(std::hypot(dxk, dyk) - w.ds[0]) / w.ds[0]);
    worst_on_curve = std::fmax(worst_on_curve, std::fabs(w.X0[2 * k + 1] - w.SurfaceHeight(w.X0[2 * k], 0.0)));
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "wall: spacing uniform to %.2e (chord vs arc), on the curve to %.2e\n",
                        worst_spacing, worst_on_curve));
  RF_CHECK(worst_spacing < 2e-3);  // chords of a curve are shorter than its arcs by O(ds^2 kappa^2)
  RF_CHECK(worst_on_curve < 1e-12);
  const double t = 0.37 * phys.period, xp = phys.WallDisplacement(t);
  RF_CHECK_NEAR(w.SurfaceHeight(3.0 + xp, t), 0.1 + 1.0 / 12, 1e-14);     // the top moves with the wall
  RF_CHECK_NEAR(w.SurfaceHeight(3.0 + xp + 6.0, t), 0.1 + 1.0 / 12, 1e-12);  // periodic
  RF_CHECK_NEAR(w.SurfaceHeight(1.0, t), 0.1, 1e-14);                       // flat part
  RF_CHECK_NEAR(w.SurfaceHeight(3.0 + xp + 0.3, t), 0.1 + w.buckle.Height(0.3), 1e-14);
  // Impossible buckles.
  Buckle b;
  RF_CHECK(rftest::Quietly([&] { return Buckle::Make(PETSC_COMM_WORLD, -0.1, 0, 5.0 / 16, &b); }) == kErrInput);
  RF_CHECK(rftest::Quietly([&] { return Buckle::Make(PETSC_COMM_WORLD, 0.5, 0, 5.0 / 16, &b); }) == kErrInput);
  WallOptions tall = wo;
  tall.buckle_height = 0.4;
  GridSpec low = spec;
  low.y_uniform = 0.5;
  low.ny_uniform = 20;
  StaggeredGrid g2;
  PetscCall(g2.Create(PETSC_COMM_WORLD, low));
  Wall w2;
  RF_CHECK(rftest::Quietly([&] { return w2.Create(PETSC_COMM_WORLD, tall, phys, g2, 2.0); }) == kErrInput);

  // Derived parameters (MODEL.md section 2 table).
  struct Row {
    double alpha, AL, d_ms, U, Re, gamma, T;
  } rows[] = {{8, 0.4189, 38.6, 0.0682, 128.0, 0.0516, 2.632},
              {12, 0.6283, 47.4, 0.0833, 156.4, 0.0346, 3.948},
              {15, 0.7854, 54.0, 0.0914, 171.6, 0.0287, 4.935}};
  for (const Row &r : rows) {
    PhysicalParameters p;
    p.alpha_deg = r.alpha;
    PetscCall(p.Derive(PETSC_COMM_WORLD));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "alpha %2g: A/L %.4f  d %.1f ms  U %.4f m/s  Re %.1f  gamma %.4f  T %.3f  eps %.4f\n", r.alpha,
                          (double)p.amplitude, 1e3 * (double)p.duration, (double)p.velocity, (double)p.reynolds,
                          (double)p.gamma, (double)p.period, (double)p.eps));
    RF_CHECK_NEAR(p.amplitude, r.AL, 5e-5);
    RF_CHECK_NEAR(1e3 * p.duration, r.d_ms, 0.05);
    RF_CHECK_NEAR(p.velocity, r.U, 5e-5);
    RF_CHECK_NEAR(p.reynolds, r.Re, 0.05);
    RF_CHECK_NEAR(p.gamma, r.gamma, 5e-5);
    RF_CHECK_NEAR(p.period, r.T, 5e-4);
    RF_CHECK_NEAR(p.eps, 0.018, 1e-12);
    RF_CHECK_NEAR(p.bending_stiffness, 3.456e-11, 1e-15);
    RF_CHECK_NEAR(p.WallVelocity(0), 1.0, 1e-12);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestGeometry)
