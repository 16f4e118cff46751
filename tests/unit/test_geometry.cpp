// The wall and its buckle (MODEL.md section 5) and the derived parameters
// (MODEL.md section 2):
//  * Table 1's R0 reproduced to three digits by the chord formula;
//  * the buckle's length about L; height H at the top; continuous height and
//    slope at the arc-fillet and fillet-wall joins;
//  * the wall's points on the curve, evenly spaced in arc length, about dx apart;
//  * the wall height function at sample points, moving with the wall;
//  * -wall_treatment boundary: the points over the bump only, at least
//    -wall_point_min_height x dy above the flat wall y = 0, at rest, with the
//    frame's shift and velocity X_p, U_w; none on a flat wall; a grid whose
//    bottom does not match the treatment is refused;
//  * Re, T, A/L, d, U, gamma, eps for 8, 12 and 15 degrees as in MODEL.md's table;
//  * impossible buckles are input errors.
#include <cmath>
#include <vector>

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
    // Table 1's radii are the chord formula's to their third digit; other heights take the formula.
    RF_CHECK(std::fabs(Buckle::RadiusFor(H[k]) - f) <= 5e-4 + 1e-12);
    RF_CHECK(Buckle::RadiusFor(1.02 * H[k]) == Buckle::ChordFormula(1.02 * H[k]));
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
  wo.treatment = WallTreatment::Immersed;  // the paper's immersed wall (the boundary treatment below)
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
  // The immersed wall is the lab frame.
  RF_CHECK(!w.InWallFrame());
  RF_CHECK(w.FrameShift(t) == 0.0 && w.FrameVelocity(t) == 0.0);
  RF_CHECK(w.PointVelocity(t) == phys.WallVelocity(t));
  {
    std::vector<double> xy;
    w.Positions(t, &xy);
    RF_CHECK(xy[0] == w.X0[0] + xp && xy[1] == w.X0[1]);
  }
  // The wall as the domain's no-slip bottom, in its own frame.
  {
    GridSpec ns = spec;
    ns.no_slip_bottom = true;
    StaggeredGrid gb;
    PetscCall(gb.Create(PETSC_COMM_WORLD, ns));
    WallOptions bo = wo;
    bo.treatment = WallTreatment::Boundary;
    Wall wb;
    PetscCall(wb.Create(PETSC_COMM_WORLD, bo, phys, gb, 2.0));
    RF_CHECK(wb.InWallFrame());
    RF_CHECK(wb.options.y_wall == 0.0);
    const PetscInt nb = wb.Points();
    const double hmin = bo.point_min_height * gb.dy;
    double lowest = 1e9, worst_gap = 0, worst_curve = 0, xmin = 1e9, xmax = -1e9;
    for (PetscInt k = 0; k < nb; ++k) {
      const double x = wb.X0[2 * k], y = wb.X0[2 * k + 1];
      lowest = std::fmin(lowest, y);
      xmin = std::fmin(xmin, x);
      xmax = std::fmax(xmax, x);
      worst_curve = std::fmax(worst_curve, std::fabs(y - wb.buckle.Height(x - wb.x_c)));
      if (k > 0)
        worst_gap = std::fmax(worst_gap, std::fabs(std::hypot(x - wb.X0[2 * k - 2], y - wb.X0[2 * k - 1]) - wb.ds[k]) /
                                             wb.ds[k]);
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "boundary wall: %d points on x in [%.4f, %.4f] (bump %.4f .. %.4f), ds = %.6f, lowest %.4f "
                          "(min %.4f), bump arc length %.6f\n",
                          (int)nb, xmin, xmax, wb.x_c - wb.buckle.xi_f, wb.x_c + wb.buckle.xi_f, wb.ds[0], lowest, hmin,
                          wb.arc_length));
    RF_CHECK(nb > 0);
    RF_CHECK_NEAR(wb.ds[0], gb.dx, 0.05 * gb.dx);
    RF_CHECK_NEAR(wb.arc_length, wb.buckle.Length(), 0.05);  // about the bump's chord, a little more
    RF_CHECK(wb.arc_length > wb.buckle.Length());
    RF_CHECK(lowest >= hmin);
    RF_CHECK(worst_curve < 1e-12);
    RF_CHECK(worst_gap < 2e-3);  // consecutive points one arc-length step apart
    RF_CHECK(xmin > wb.x_c - wb.buckle.xi_f && xmax < wb.x_c + wb.buckle.xi_f);
    // The lowest points kept lie within one step of the min height: nothing above it is dropped.
    RF_CHECK(wb.buckle.Height(xmin - wb.x_c - wb.ds[0]) < hmin || xmin - wb.ds[0] < wb.x_c - wb.buckle.xi_f);
    // At rest in their frame; the frame moves with the wall.
    std::vector<double> xy;
    wb.Positions(t, &xy);
    bool same = xy.size() == wb.X0.size();
    for (size_t m = 0; same && m < xy.size(); ++m) same = xy[m] == wb.X0[m];
    RF_CHECK(same);
    RF_CHECK(wb.PointVelocity(t) == 0.0);
    RF_CHECK_NEAR(wb.FrameShift(t), phys.WallDisplacement(t), 1e-15);
    RF_CHECK_NEAR(wb.FrameVelocity(t), phys.WallVelocity(t), 1e-15);
    RF_CHECK_NEAR(wb.SurfaceHeight(3.0, t), 1.0 / 12, 1e-14);  // the top stays at x_c
    RF_CHECK_NEAR(wb.SurfaceHeight(3.3, t), wb.buckle.Height(0.3), 1e-14);
    RF_CHECK_NEAR(wb.SurfaceHeight(1.0, t), 0.0, 1e-14);
    RF_CHECK_NEAR(wb.BumpHeight(3.0 + 6.0, t), 1.0 / 12, 1e-12);  // periodic
    // A higher minimum keeps fewer points.
    WallOptions hi = bo;
    hi.point_min_height = 2.0;
    Wall wh;
    PetscCall(wh.Create(PETSC_COMM_WORLD, hi, phys, gb, 2.0));
    RF_CHECK(wh.Points() < nb && wh.Points() > 0);
    // A flat wall is the bottom alone: no points.
    WallOptions flat = bo;
    flat.buckle_height = 0;
    Wall wf;
    PetscCall(wf.Create(PETSC_COMM_WORLD, flat, phys, gb, 2.0));
    RF_CHECK(wf.Points() == 0);
    // The treatment and the grid's bottom must agree.
    Wall wx;
    RF_CHECK(rftest::Quietly([&] { return wx.Create(PETSC_COMM_WORLD, bo, phys, g, 2.0); }) == PETSC_ERR_ORDER);
    RF_CHECK(rftest::Quietly([&] { return wx.Create(PETSC_COMM_WORLD, wo, phys, gb, 2.0); }) == PETSC_ERR_ORDER);
  }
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
