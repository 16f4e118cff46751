// Grid generation: cell counts, spacings, the stretched layer landing exactly on
// the top of the domain, refinement, and the errors for impossible grids.
#include "grid/staggered_grid.hpp"
#include "testing.hpp"

using rf::GridSpec;
using rf::StaggeredGrid;

static PetscErrorCode CheckGrid(const StaggeredGrid &g, PetscInt nx, PetscInt nyu, PetscInt nys, double q_nominal) {
  PetscFunctionBeginUser;
  RF_CHECK(g.nx == nx);
  RF_CHECK(g.ny_uniform == nyu);
  RF_CHECK(g.ny_stretched == nys);
  RF_CHECK(g.ny == nyu + nys);
  RF_CHECK(g.yf.front() == 0.0);
  RF_CHECK(g.yf.back() == g.ly);  // exactly
  RF_CHECK_NEAR(g.yf[g.ny_uniform], g.y_uniform, 0.0);
  RF_CHECK_NEAR(g.xf.back(), g.lx, 1e-12);
  for (PetscInt i = 0; i < g.nx; ++i) RF_CHECK_NEAR(g.xf[i + 1] - g.xf[i], g.dx, 1e-12);
  for (PetscInt j = 0; j < g.ny_uniform; ++j) RF_CHECK_NEAR(g.hy[j], g.dy, 1e-12);
  // Geometric growth above the band, by the ratio reported, close to the nominal one.
  for (PetscInt j = g.ny_uniform; j < g.ny; ++j) {
    const double prev = (j == g.ny_uniform) ? g.dy : g.hy[j - 1];
    RF_CHECK_NEAR(g.hy[j] / prev, g.stretch_used, 1e-9);
  }
  RF_CHECK_NEAR(g.stretch_used, q_nominal, 0.01 * q_nominal);
  for (PetscInt j = 0; j < g.ny; ++j) {
    RF_CHECK_NEAR(g.yc[j], 0.5 * (g.yf[j] + g.yf[j + 1]), 1e-14);
    if (j > 0) RF_CHECK_NEAR(g.hyc[j], g.yc[j] - g.yc[j - 1], 1e-14);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestGrid() {
  PetscFunctionBeginUser;
  // The paper's grid (MODEL.md section 4): 360 x (60 + 16) cells, ratio ~1.1.
  {
    GridSpec spec;  // defaults are the paper's grid
    StaggeredGrid g;
    PetscCall(g.Create(PETSC_COMM_WORLD, spec));
    PetscCall(CheckGrid(g, 360, 60, 16, 1.1));
    RF_CHECK_NEAR(g.dx, 1.0 / 60, 1e-15);
    RF_CHECK_NEAR(g.dy, 1.0 / 40, 1e-15);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "paper grid: %d x %d, stretch ratio used %.6f\n", (int)g.nx, (int)g.ny,
                          (double)g.stretch_used));
  }
  // The paper's refinements by 1.5 and 2.25: every count scales, ratio ~ 1.1^(1/r).
  const double refines[] = {1.5, 2.25};
  const PetscInt expect[][3] = {{540, 90, 24}, {810, 135, 36}};
  for (int k = 0; k < 2; ++k) {
    GridSpec spec;
    spec.refine = refines[k];
    StaggeredGrid g;
    PetscCall(g.Create(PETSC_COMM_WORLD, spec));
    PetscCall(CheckGrid(g, expect[k][0], expect[k][1], expect[k][2], std::pow(1.1, 1.0 / refines[k])));
  }
  // A grid without a stretched layer.
  {
    GridSpec spec;
    spec.ly = spec.y_uniform;
    StaggeredGrid g;
    PetscCall(g.Create(PETSC_COMM_WORLD, spec));
    PetscCall(CheckGrid(g, 360, 60, 0, 1.0));
  }
  // StretchedLayer: with a ratio of exactly 1 and a whole number of cells the
  // ratio stays 1; otherwise the top lands exactly.
  {
    PetscInt n;
    PetscReal q;
    PetscCall(rf::StretchedLayer(0.1, 1.0, 1.0, &n, &q));
    RF_CHECK(n == 10);
    RF_CHECK_NEAR(q, 1.0, 1e-12);
    PetscCall(rf::StretchedLayer(0.025, 1.0, 1.1, &n, &q));
    double s = 0, h = 0.025;
    for (PetscInt k = 0; k < n; ++k) s += (h *= q);
    RF_CHECK_NEAR(s, 1.0, 1e-12);
  }
  // Impossible grids are input errors.
  struct Bad {
    const char *what;
    GridSpec spec;
  };
  std::vector<Bad> bad;
  GridSpec s0;
  Bad b;
  b = {"negative length", s0}; b.spec.lx = -1; bad.push_back(b);
  b = {"zero height", s0}; b.spec.ly = 0; bad.push_back(b);
  b = {"zero cells", s0}; b.spec.nx = 0; bad.push_back(b);
  b = {"ratio below 1", s0}; b.spec.stretch_ratio = 0.9; bad.push_back(b);
  b = {"band above the top", s0}; b.spec.y_uniform = 3.0; bad.push_back(b);
  b = {"refinement to too few cells", s0}; b.spec.refine = 0.01; bad.push_back(b);
  b = {"negative refinement", s0}; b.spec.refine = -1; bad.push_back(b);
  for (const Bad &x : bad) {
    PetscErrorCode e = rftest::Quietly([&] { return x.spec.Validate(PETSC_COMM_WORLD); });
    if (e != rf::kErrInput) rftest::Fail(__FILE__, __LINE__, "expected an input error for", x.what);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestGrid)
