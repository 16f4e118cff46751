// Interpolation and spreading on the staggered grid (run on 1 and 2 ranks):
//  * adjoint to round-off: sum_k U_k . F_k ds_k == sum_ij u_ij . f_ij dx dy for
//    random u, v, F, with points near the periodic seam (x < 0, x ~ 0, x ~ lx,
//    x > lx) and near the subdomain edges of every rank;
//  * a constant field interpolates exactly (both kernels);
//  * a point whose support leaves the uniform band is an error;
//  * points set again with the leading ones unchanged (their weights kept)
//    interpolate to the bit as a fresh transfer's, also after a rejected set;
//  * the blocks of J S from IBTransfer::AppendGram, for two sets of points,
//    give the same velocities as spreading and interpolating (to round-off);
//  * the flaps' penalty forcing (ib/penalty_forcing.hpp), its Richardson
//    iteration run to convergence on points dx/2 apart, leaves the force of
//    its implicit equation, G = eps [beta1 I + beta2 (J u** - V)] with J u**
//    interpolated afresh from the u** it returns;
//  * with the no-slip bottom (GridSpec::no_slip_bottom), for points 0, 0.5, 1,
//    1.5 and 3 dy from the wall (also at the seam): adjoint to round-off; a
//    point on the wall interpolates exactly 0 from a random field and spreads
//    nothing; a shear flow u = c y, v = d y (its own no-slip extension) is
//    interpolated exactly, which fails if the fold's sign were +1 or the
//    weights below the wall were dropped; the row sums of J S of isolated
//    points equal the folded 1-D sums computed here from the kernel; the Gram
//    blocks match spreading and interpolating; a point below the wall is an
//    error, and a free-slip grid still rejects a support crossing y = 0.
#include <cmath>
#include <random>

#include "ib/penalty_forcing.hpp"
#include "ib/transfer.hpp"
#include "testing.hpp"

using namespace rf;

// J S F over two sets A, B (F, ds: A's points then B's) from the four Gram
// blocks against spreading both sets into fx, fy and interpolating: the largest
// difference and the largest value.
static PetscErrorCode GramAgainstTransfers(const IBTransfer &A, const IBTransfer &B, const std::vector<double> &F,
                                           const std::vector<double> &ds, Vec fx, Vec fy, double *worst,
                                           double *scale) {
  PetscFunctionBeginUser;
  const PetscInt na = A.Points(), np = na + B.Points();
  PetscCall(VecSet(fx, 0));
  PetscCall(VecSet(fy, 0));
  PetscCall(A.Spread(0, na, F.data(), ds.data(), fx, fy));
  PetscCall(B.Spread(0, np - na, F.data() + 2 * na, ds.data() + na, fx, fy));
  std::vector<double> Ua, Ub;
  PetscCall(A.Interpolate(fx, fy, &Ua));
  PetscCall(B.Interpolate(fx, fy, &Ub));
  *worst = *scale = 0;
  for (int c = 0; c < 2; ++c) {
    std::vector<GramEntry> ent;
    A.AppendGram(A, c, 0, 0, &ent);
    A.AppendGram(B, c, 0, na, &ent);
    B.AppendGram(A, c, na, 0, &ent);
    B.AppendGram(B, c, na, na, &ent);
    std::vector<double> JSF(np, 0.0);
    for (const GramEntry &e : ent) JSF[e.row] += e.value * ds[e.col] * F[2 * e.col + c];
    for (PetscInt k = 0; k < np; ++k) {
      const double ref = k < na ? Ua[2 * k + c] : Ub[2 * (k - na) + c];
      *worst = std::fmax(*worst, std::fabs(JSF[k] - ref));
      *scale = std::fmax(*scale, std::fabs(ref));
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestTransfer() {
  PetscFunctionBeginUser;
  GridSpec spec;  // the paper's grid, coarsened in x so that subdomains are small
  spec.nx = 90;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  // Points: seam, every rank's subdomain edges (in x and y), and random ones.
  std::vector<double> xy;
  const double ys[] = {0.1, 0.37, 0.75, 1.2};
  for (double x : {-0.004, 0.0, 0.003, 3.0, 6.0 - 0.002, 6.0, 6.01}) {
    for (double y : ys) {
      xy.push_back(x);
      xy.push_back(y);
    }
  }
  const PetscInt *lx, *ly;
  PetscInt m, n;
  PetscCall(DMDAGetInfo(g.da, nullptr, nullptr, nullptr, nullptr, &m, &n, nullptr, nullptr, nullptr, nullptr, nullptr,
                        nullptr, nullptr));
  PetscCall(DMDAGetOwnershipRanges(g.da, &lx, &ly, nullptr));
  PetscInt acc = 0;
  for (PetscInt r = 0; r < m; ++r) {
    acc += lx[r];
    for (double d : {-0.5, 0.0, 0.3}) {
      xy.push_back((acc + d) * g.dx);
      xy.push_back(0.6);
    }
  }
  acc = 0;
  for (PetscInt r = 0; r < n; ++r) {
    acc += ly[r];
    const double y = acc < g.ny_uniform ? (acc + 0.2) * g.dy : 1.0;
    if (y > 0.06 && y < 1.44) {
      xy.push_back(2.0);
      xy.push_back(y);
    }
  }
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> ux(-1, 7), uy(0.06, 1.44), uf(-1, 1);
  for (int k = 0; k < 50; ++k) {
    xy.push_back(ux(gen));
    xy.push_back(uy(gen));
  }
  const PetscInt np = (PetscInt)(xy.size() / 2);
  std::vector<double> F(2 * np), ds(np);
  for (PetscInt k = 0; k < np; ++k) {
    F[2 * k] = uf(gen);
    F[2 * k + 1] = uf(gen);
    ds[k] = 0.01 + 0.005 * uf(gen);
  }

  Vec u, v, fx, fy;
  PetscCall(DMCreateGlobalVector(g.da, &u));
  PetscCall(VecDuplicate(u, &v));
  PetscCall(VecDuplicate(u, &fx));
  PetscCall(VecDuplicate(u, &fy));
  PetscRandom rnd;
  PetscCall(PetscRandomCreate(PETSC_COMM_WORLD, &rnd));
  PetscCall(PetscRandomSetSeed(rnd, 99));
  PetscCall(PetscRandomSeed(rnd));
  for (KernelType type : {KernelType::Peskin4, KernelType::Roma3}) {
    DeltaKernel kernel;
    kernel.type = type;
    IBTransfer T;
    PetscCall(T.Create(g, kernel));
    PetscCall(T.SetPoints(xy, {{"test points", 0, np}}));
    // Adjointness.
    PetscCall(VecSetRandom(u, rnd));
    PetscCall(VecSetRandom(v, rnd));
    std::vector<double> U;
    PetscCall(T.Interpolate(u, v, &U));
    PetscCall(VecSet(fx, 0));
    PetscCall(VecSet(fy, 0));
    PetscCall(T.Spread(0, np, F.data(), ds.data(), fx, fy));
    double lag = 0;
    for (PetscInt k = 0; k < np; ++k) lag += (U[2 * k] * F[2 * k] + U[2 * k + 1] * F[2 * k + 1]) * ds[k];
    PetscScalar eu, ev;
    PetscCall(VecDot(u, fx, &eu));
    PetscCall(VecDot(v, fy, &ev));
    const double eul = (PetscRealPart(eu) + PetscRealPart(ev)) * g.dx * g.dy;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: <J u, F>_ds = %.15f, <u, S F>_dxdy = %.15f, difference %.2e\n",
                          kernel.Name(), lag, eul, std::fabs(lag - eul)));
    RF_CHECK(std::fabs(lag - eul) <= 1e-12 * (1 + std::fabs(lag)));
    // Constant fields interpolate exactly.
    PetscCall(VecSet(u, 0.8));
    PetscCall(VecSet(v, -0.3));
    {
      PetscScalar **a;  // v = 0 on the wall row j = 0, as the solver keeps it; no point reaches it
      PetscCall(DMDAVecGetArray(g.da, v, &a));
      if (g.ys == 0)
        for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) a[0][i] = 0;
      PetscCall(DMDAVecRestoreArray(g.da, v, &a));
    }
    PetscCall(T.Interpolate(u, v, &U));
    double worst = 0;
    for (PetscInt k = 0; k < np; ++k) worst = std::fmax(worst, std::fmax(std::fabs(U[2 * k] - 0.8), std::fabs(U[2 * k + 1] + 0.3)));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: constant field, max interpolation error %.2e\n", kernel.Name(), worst));
    RF_CHECK(worst < 1e-14);
    // Total force is conserved: sum f dx dy = sum F ds.
    PetscScalar sfx;
    PetscCall(VecSum(fx, &sfx));
    double sF = 0;
    for (PetscInt k = 0; k < np; ++k) sF += F[2 * k] * ds[k];
    RF_CHECK_NEAR(PetscRealPart(sfx) * g.dx * g.dy, sF, 1e-13);
    // Points set again with the leading ones unchanged (their weights kept)
    // interpolate to the bit as a fresh transfer's: the rest moved, one point
    // more, three fewer, and after a rejected point.
    {
      PetscCall(VecSetRandom(u, rnd));
      PetscCall(VecSetRandom(v, rnd));
      std::vector<double> moved = xy;
      for (size_t m = xy.size() / 2; m < xy.size(); ++m) moved[m] += 0.013;
      std::vector<double> more = moved, fewer(moved.begin(), moved.end() - 6), rejected = moved;
      more.push_back(2.0);
      more.push_back(0.7);
      rejected[rejected.size() - 1] = 1.49;  // the last point's support leaves the uniform band
      RF_CHECK(rftest::Quietly([&] { return T.SetPoints(rejected, {{"rejected", 0, np}}); }) != PETSC_SUCCESS);
      double diff = 0;
      for (const std::vector<double> *pts : {&moved, &more, &fewer, &xy}) {
        const PetscInt n = (PetscInt)(pts->size() / 2);
        IBTransfer fresh;
        PetscCall(fresh.Create(g, kernel));
        PetscCall(fresh.SetPoints(*pts, {{"fresh", 0, n}}));
        PetscCall(T.SetPoints(*pts, {{"again", 0, n}}));
        std::vector<double> Uf, Ut;
        PetscCall(fresh.Interpolate(u, v, &Uf));
        PetscCall(T.Interpolate(u, v, &Ut));
        RF_CHECK(Uf.size() == Ut.size());
        for (size_t m = 0; m < std::min(Uf.size(), Ut.size()); ++m) diff = std::fmax(diff, std::fabs(Uf[m] - Ut[m]));
      }
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: points set again, kept weights against fresh: max |difference| %.1e\n",
                            kernel.Name(), diff));
      RF_CHECK(diff == 0.0);
    }
    // A point too close to the top of the uniform band.
    std::vector<double> bad = {1.0, 1.49};
    PetscErrorCode e = rftest::Quietly([&] { return T.SetPoints(bad, {{"bad", 0, 1}}); });
    RF_CHECK(e == rf::kErrRuntime);

    // AppendGram: the test points split into two sets a, b.
    {
      const PetscInt na = np / 2, nb = np - na;
      std::vector<double> xa(xy.begin(), xy.begin() + 2 * na), xb(xy.begin() + 2 * na, xy.end());
      IBTransfer A, B;
      PetscCall(A.Create(g, kernel));
      PetscCall(B.Create(g, kernel));
      PetscCall(A.SetPoints(xa, {{"a", 0, na}}));
      PetscCall(B.SetPoints(xb, {{"b", 0, nb}}));
      double worst, scale;
      PetscCall(GramAgainstTransfers(A, B, F, ds, fx, fy, &worst, &scale));
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: J S F from the Gram blocks against spreading and interpolating: "
                            "max difference %.2e (values up to %.2e)\n", kernel.Name(), worst, scale));
      RF_CHECK(scale > 0 && worst <= 1e-12 * scale);
    }

    // PenaltyForcing: the Richardson iteration run to convergence on a
    // flap-like row of points dx/2 apart (nearly singular J S) across the
    // seam, with random u*, V and I, against its implicit equation.
    {
      std::vector<double> xf, dsf, V(160), I(160);
      for (int k = 0; k < 80; ++k) {
        xf.insert(xf.end(), {5.6 + 0.5 * k * g.dx, 0.4 + 0.2 * k * g.dy});
        dsf.push_back(k == 0 || k == 79 ? 0.25 * g.dx : 0.5 * g.dx);
      }
      IBTransfer T;
      PetscCall(T.Create(g, kernel));
      PetscCall(T.SetPoints(xf, {{"flap", 0, 80}}));
      PetscCall(VecSetRandom(u, rnd));
      PetscCall(VecSetRandom(v, rnd));
      for (int m = 0; m < 160; ++m) {
        V[m] = uf(gen);
        I[m] = 1e-3 * uf(gen);
      }
      PenaltyForcing iter;
      PetscCall(iter.Create(g));
      const double eps = 0.018, beta1 = -1e3, beta2 = -3e3, dt = 0.01;  // alpha = dt eps |beta2| = 0.54
      std::vector<double> G, W, Jnew;
      PetscCall(iter.Apply(T, dsf, V, I, eps, beta1, beta2, dt, 20000, 1e-13, u, v, &G, &W));
      PetscCall(T.Interpolate(u, v, &Jnew));
      double e = 0, sG = 0;
      for (int m = 0; m < 160; ++m) {
        e = std::fmax(e, std::fabs(G[m] - eps * (beta1 * I[m] + beta2 * (Jnew[m] - V[m]))));
        sG = std::fmax(sG, std::fabs(G[m]));
      }
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: penalty forcing: %d Richardson iterations (residual %.1e): "
                            "G against eps [beta1 I + beta2 (J u** - V)] %.2e (values up to %.2e)\n", kernel.Name(),
                            (int)iter.last_iterations, iter.last_residual, e, sG));
      RF_CHECK(iter.last_residual < 1e-13 && sG > 0.1 && e < 1e-10 * sG);
    }
  }
  PetscCall(PetscRandomDestroy(&rnd));
  Vec *vecs[] = {&u, &v, &fx, &fy};
  for (Vec *x : vecs) PetscCall(VecDestroy(x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// sum_m f_m^2 of the 1-D y-weights of a point at Y folded at the no-slip wall,
// written out from the kernel: u (faces = false) at (j + 1/2) dy with the
// ghosts u(-1 - m) = -u(m); v (faces = true) at j dy with v(0) = 0 and
// v(-m) = -v(m). Also the folded sum sum_m f_m in *sum.
static double FoldedSquares(const DeltaKernel &kernel, double Y, double dy, bool faces, double *sum) {
  const double off = faces ? 0.0 : 0.5, y = Y / dy;
  double sq = 0;
  *sum = 0;
  for (int m = faces ? 1 : 0; m < 10; ++m) {
    const double mirror = faces ? -m : -1 - m;
    const double f = kernel(m + off - y) - kernel(mirror + off - y);
    sq += f * f;
    *sum += f;
  }
  return sq;
}

static PetscErrorCode TestNoSlipWall() {
  PetscFunctionBeginUser;
  GridSpec spec;
  spec.nx = 90;
  spec.no_slip_bottom = true;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  GridSpec free_spec;
  free_spec.nx = 90;
  StaggeredGrid gf;
  PetscCall(gf.Create(PETSC_COMM_WORLD, free_spec));
  const double dists[] = {0.0, 0.5, 1.0, 1.5, 3.0};  // in dy from the wall
  // x positions: the seam (both sides), cell-unaligned interior points.
  const double xs[] = {-0.004, 0.0013, 6.0 - 0.002, 1.234, 3.0 + 0.37 * g.dx, 4.5 + 0.81 * g.dx};
  Vec u, v, fx, fy;
  PetscCall(DMCreateGlobalVector(g.da, &u));
  PetscCall(VecDuplicate(u, &v));
  PetscCall(VecDuplicate(u, &fx));
  PetscCall(VecDuplicate(u, &fy));
  PetscRandom rnd;
  PetscCall(PetscRandomCreate(PETSC_COMM_WORLD, &rnd));
  PetscCall(PetscRandomSetSeed(rnd, 2026));
  PetscCall(PetscRandomSeed(rnd));
  std::mt19937 gen(26);
  std::uniform_real_distribution<double> uf(-1, 1);
  for (KernelType type : {KernelType::Peskin4, KernelType::Roma3}) {
    DeltaKernel kernel;
    kernel.type = type;
    // Adjointness, per distance from the wall.
    for (double d : dists) {
      std::vector<double> xy, F, ds;
      for (double x : xs) {
        xy.insert(xy.end(), {x, d * g.dy});
        F.insert(F.end(), {uf(gen), uf(gen)});
        ds.push_back(0.01 + 0.005 * uf(gen));
      }
      const PetscInt np = (PetscInt)ds.size();
      IBTransfer T;
      PetscCall(T.Create(g, kernel));
      PetscCall(T.SetPoints(xy, {{"near the wall", 0, np}}));
      PetscCall(VecSetRandom(u, rnd));
      PetscCall(VecSetRandom(v, rnd));  // v(j = 0) random too: it must not be read
      std::vector<double> U;
      PetscCall(T.Interpolate(u, v, &U));
      PetscCall(VecSet(fx, 0));
      PetscCall(VecSet(fy, 0));
      PetscCall(T.Spread(0, np, F.data(), ds.data(), fx, fy));
      double lag = 0, mag = 0;
      for (PetscInt k = 0; k < np; ++k) {
        lag += (U[2 * k] * F[2 * k] + U[2 * k + 1] * F[2 * k + 1]) * ds[k];
        mag += (std::fabs(U[2 * k] * F[2 * k]) + std::fabs(U[2 * k + 1] * F[2 * k + 1])) * ds[k];
      }
      PetscScalar eu, ev;
      PetscCall(VecDot(u, fx, &eu));
      PetscCall(VecDot(v, fy, &ev));
      const double eul = (PetscRealPart(eu) + PetscRealPart(ev)) * g.dx * g.dy;
      PetscReal nfx, nfy;
      PetscCall(VecNorm(fx, NORM_INFINITY, &nfx));
      PetscCall(VecNorm(fy, NORM_INFINITY, &nfy));
      double umax = 0;
      for (double x : U) umax = std::fmax(umax, std::fabs(x));
      if (d == 0.0) {
        // On the wall: the wall's velocity (0) exactly, and nothing spread.
        PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s, no-slip wall, point on the wall: max |J u| = %.2e from a "
                              "random field, max |S F| = %.2e\n", kernel.Name(), umax, (double)std::fmax(nfx, nfy)));
        RF_CHECK(umax <= 1e-14 && nfx <= 1e-14 && nfy <= 1e-14);
      } else {
        const double rel = std::fabs(lag - eul) / mag;
        PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s, no-slip wall, points %.1f dy from the wall: <J u, F>_ds = "
                              "%.15f, <u, S F>_dxdy = %.15f, relative difference %.2e\n", kernel.Name(), d, lag,
                              eul, rel));
        RF_CHECK(mag > 1e-3 && rel <= 1e-13);
      }
    }

    // All distances together with random points in the lowest 3 dy: the
    // shear flow u = c y, v = d y (odd in y: its own no-slip extension) is
    // interpolated exactly; the Gram blocks against spreading and interpolating.
    std::vector<double> xy, F, ds;
    for (double d : dists)
      for (double x : xs) xy.insert(xy.end(), {x, d * g.dy});
    std::uniform_real_distribution<double> ux(-0.5, 6.5), uy(0.0, 3.0 * g.dy);
    for (int k = 0; k < 40; ++k) xy.insert(xy.end(), {ux(gen), uy(gen)});
    // A row of points dx/2 apart close to the wall, so that supports overlap.
    for (int k = 0; k < 12; ++k) xy.insert(xy.end(), {5.9 + 0.5 * k * g.dx, (0.2 + 0.25 * k) * g.dy});
    const PetscInt np = (PetscInt)(xy.size() / 2);
    for (PetscInt k = 0; k < np; ++k) {
      F.insert(F.end(), {uf(gen), uf(gen)});
      ds.push_back(0.01 + 0.005 * uf(gen));
    }
    IBTransfer T;
    PetscCall(T.Create(g, kernel));
    PetscCall(T.SetPoints(xy, {{"near the wall", 0, np}}));
    const double cu = 0.7, cv = -1.3;
    {
      PetscScalar **a, **b;
      PetscCall(DMDAVecGetArray(g.da, u, &a));
      PetscCall(DMDAVecGetArray(g.da, v, &b));
      for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
        for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
          a[j][i] = cu * g.yc[j];
          b[j][i] = cv * g.yf[j];
        }
      PetscCall(DMDAVecRestoreArray(g.da, u, &a));
      PetscCall(DMDAVecRestoreArray(g.da, v, &b));
    }
    std::vector<double> U;
    PetscCall(T.Interpolate(u, v, &U));
    double eshear = 0, sshear = 0;
    for (PetscInt k = 0; k < np; ++k) {
      const double Y = xy[2 * k + 1];
      eshear = std::fmax(eshear, std::fmax(std::fabs(U[2 * k] - cu * Y), std::fabs(U[2 * k + 1] - cv * Y)));
      sshear = std::fmax(sshear, std::fabs(cv * Y));
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s, no-slip wall: shear flow u = %g y, v = %g y interpolated at %d "
                          "points in the lowest 3 dy, max error %.2e (values up to %.2e)\n", kernel.Name(), cu, cv,
                          (int)np, eshear, sshear));
    RF_CHECK(eshear <= 1e-15);
    {
      const PetscInt na = np / 2;
      std::vector<double> xa(xy.begin(), xy.begin() + 2 * na), xb(xy.begin() + 2 * na, xy.end());
      IBTransfer A, B;
      PetscCall(A.Create(g, kernel));
      PetscCall(B.Create(g, kernel));
      PetscCall(A.SetPoints(xa, {{"a", 0, na}}));
      PetscCall(B.SetPoints(xb, {{"b", 0, np - na}}));
      double worst, scale;
      PetscCall(GramAgainstTransfers(A, B, F, ds, fx, fy, &worst, &scale));
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s, no-slip wall: J S F from the Gram blocks against spreading and "
                            "interpolating: max difference %.2e (values up to %.2e)\n", kernel.Name(), worst, scale));
      RF_CHECK(scale > 0 && worst <= 1e-12 * scale);
    }

    // Row sums of J S of isolated points (one per distance, 1 apart in x)
    // against the folded 1-D sums: r = ds / (dx dy) sum_i phi_i^2 sum_m f_m^2;
    // the total force given to the fluid: F ds times the folded sum.
    {
      std::vector<double> xr, dsr, Fr;
      const double yr[] = {0.0, 0.25, 0.5, 1.0, 1.5, 1.9, 3.0};
      for (size_t k = 0; k < sizeof yr / sizeof yr[0]; ++k) {
        xr.insert(xr.end(), {0.5 + 0.8 * k + 0.3 * g.dx, yr[k] * g.dy});
        dsr.push_back(g.dx * (1 + 0.1 * k));
      }
      const PetscInt nr = (PetscInt)dsr.size();
      IBTransfer R;
      PetscCall(R.Create(g, kernel));
      PetscCall(R.SetPoints(xr, {{"isolated", 0, nr}}));
      std::vector<double> r;
      PetscCall(R.RowSums(0, nr, dsr.data(), fx, fy, &r));
      double worst = 0;
      for (PetscInt k = 0; k < nr; ++k) {
        double sxu = 0, sxv = 0, sumu, sumv;
        for (int i = -5; i <= 5; ++i) {
          const double xi = xr[2 * k] / g.dx;
          const double pu = kernel(std::floor(xi) + i - xi), pv = kernel(std::floor(xi - 0.5) + i + 0.5 - xi);
          sxu += pu * pu;
          sxv += pv * pv;
        }
        const double c0 = dsr[k] / (g.dx * g.dy);
        const double ru = c0 * sxu * FoldedSquares(kernel, xr[2 * k + 1], g.dy, false, &sumu);
        const double rv = c0 * sxv * FoldedSquares(kernel, xr[2 * k + 1], g.dy, true, &sumv);
        const double e = std::fmax(std::fabs(r[2 * k] - ru), std::fabs(r[2 * k + 1] - rv)) / std::fmax(ru, rv);
        worst = std::fmax(worst, std::isfinite(e) ? e : std::fabs(r[2 * k]) + std::fabs(r[2 * k + 1]));
        PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s, no-slip wall: point %.2f dy from the wall: row sums of J S "
                              "%.6f, %.6f (u, v); folded 1-D: %.6f, %.6f; folded weight sums %.4f, %.4f\n",
                              kernel.Name(), yr[k], r[2 * k], r[2 * k + 1], ru, rv, sumu, sumv));
        if (yr[k] == 0.0) RF_CHECK(r[2 * k] == 0.0 && r[2 * k + 1] == 0.0);
        // Total force given to the fluid by this point alone.
        const double Fu = 0.6, Fv = -0.9;
        const double Fk[2] = {Fu, Fv};
        PetscCall(VecSet(fx, 0));
        PetscCall(VecSet(fy, 0));
        PetscCall(R.Spread(k, 1, Fk, &dsr[k], fx, fy));
        PetscScalar sfx, sfy;
        PetscCall(VecSum(fx, &sfx));
        PetscCall(VecSum(fy, &sfy));
        RF_CHECK_NEAR(PetscRealPart(sfx) * g.dx * g.dy, Fu * dsr[k] * sumu, 1e-15);
        RF_CHECK_NEAR(PetscRealPart(sfy) * g.dx * g.dy, Fv * dsr[k] * sumv, 1e-15);
      }
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s, no-slip wall: row sums against the folded 1-D sums: max "
                            "relative difference %.2e\n", kernel.Name(), worst));
      RF_CHECK(worst <= 1e-14);
    }

    // A point below the wall is an error; so is, on the free-slip grid, a
    // support crossing y = 0.
    {
      IBTransfer B, Ff;
      PetscCall(B.Create(g, kernel));
      PetscCall(Ff.Create(gf, kernel));
      std::vector<double> below = {1.0, -1e-9};
      PetscErrorCode e = rftest::Quietly([&] { return B.SetPoints(below, {{"below", 0, 1}}); });
      RF_CHECK(e == rf::kErrRuntime);
      std::vector<double> near = {1.0, 0.5 * g.dy};
      e = rftest::Quietly([&] { return Ff.SetPoints(near, {{"near", 0, 1}}); });
      RF_CHECK(e == rf::kErrRuntime);
      std::vector<double> top = {1.0, g.y_uniform - 0.5 * g.dy};
      e = rftest::Quietly([&] { return B.SetPoints(top, {{"top", 0, 1}}); });
      RF_CHECK(e == rf::kErrRuntime);
    }
  }
  PetscCall(PetscRandomDestroy(&rnd));
  Vec *vecs[] = {&u, &v, &fx, &fy};
  for (Vec *x : vecs) PetscCall(VecDestroy(x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestTransferAll() {
  PetscFunctionBeginUser;
  PetscCall(TestTransfer());
  PetscCall(TestNoSlipWall());
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestTransferAll)
