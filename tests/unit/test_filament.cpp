// The filament solver without fluid, against exact answers:
//  * a chain hanging at rest under gravity g: the tension tends to T(s) = g (1 - s)
//    at second order in dt (the discrete masses below each edge add up to
//    1 - s_{e+1/2}) and the chain does not move;
//  * after a step from an arbitrary bent shape, every edge keeps its length to
//    round-off (the constraint projection);
//  * two hanging chains whose tips are pulled apart: the tip spring holds them
//    with |d| - Delta = lambda / k, lambda > 0, for a stiff and a rigid (k = 0)
//    spring; pushed together, it does not act (lambda = 0);
//  * the consistent step (FilamentSystem::consistent): the chain's static
//    tension to round-off; the tip spring's tests again;
//  * the linearisation of a step (FilamentSystem::LinearResponse, the flaps'
//    response in the constraint coupling's Schur complement) against central
//    differences of the consistent step, with the tip spring slack and taut
//    (exact);
//  * the block-tridiagonal solver of the consistent step's Newton systems
//    against a general sparse LU of the same matrix, and its refusal of a
//    singular block;
//  * the slip statistics of the coupling (max, free end, weighted RMS) on a
//    hand-computed example.
#include <Eigen/SparseLU>
#include <cmath>
#include <random>

#include "ib/feedback.hpp"
#include "structure/filament_system.hpp"
#include "testing.hpp"

using namespace rf;

static std::vector<double> Straight(PetscInt n, Eigen::Vector2d base, Eigen::Vector2d dir) {
  std::vector<double> X(2 * n);
  for (PetscInt k = 0; k < n; ++k) {
    X[2 * k] = base[0] + k * dir[0] / (n - 1);
    X[2 * k + 1] = base[1] + k * dir[1] / (n - 1);
  }
  return X;
}

static PetscErrorCode TestFilament() {
  PetscFunctionBeginUser;
  const PetscInt n = 60;
  // Hanging chain at rest: T -> g (1 - s) as dt -> 0 (the Gauss-Newton
  // projection applies its tension increments along edges that move within the
  // iteration, an O(dt^2) effect), and the chain does not move.
  {
    std::vector<double> errs;
    for (double dt : {2e-3, 1e-3, 5e-4}) {
      FilamentSystem sys;
      sys.flaps.resize(1);
      PetscCall(sys.flaps[0].Init(PETSC_COMM_WORLD, "chain", Straight(n, {0, 0}, {0, -1}), 1e-9,
                                  BaseCondition::Hinged, {0, -1}));
      const double g = 10;
      std::vector<std::vector<double>> f(1, std::vector<double>(2 * n, 0.0));
      for (PetscInt k = 0; k < n; ++k) f[0][2 * k + 1] = -g;
      for (int s = 0; s < 5; ++s) PetscCall(sys.Step(PETSC_COMM_WORLD, dt, {Eigen::Vector2d(0, 0)}, f, 0.0, {}));
      const Filament &c = sys.flaps[0];
      double terr = 0, xerr = 0;
      for (PetscInt e = 0; e < n - 1; ++e) terr = std::fmax(terr, std::fabs(c.T[e] - g * (1 - (e + 0.5) / (n - 1))));
      const std::vector<double> X0 = Straight(n, {0, 0}, {0, -1});
      for (PetscInt k = 0; k < 2 * n; ++k) xerr = std::fmax(xerr, std::fabs(c.X[k] - X0[k]));
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "hanging chain at rest, dt = %g: |T - g(1-s)| = %.3e, displacement %.2e\n",
                            dt, terr, xerr));
      RF_CHECK(xerr < 1e-12);
      errs.push_back(terr);
    }
    const auto p = rftest::Orders(errs, 2);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  observed order of the tension error in dt: %.2f, %.2f\n", p[0], p[1]));
    RF_CHECK_GE(p[1], 1.8);
    RF_CHECK(errs[1] < 1e-3 * 10);  // below 0.1 % of g at dt = 1e-3
  }
  // The consistent step (the constraint coupling's): the tension is the
  // multiplier of the final edges, so the chain at rest has the discrete
  // static tension g (1 - s_{e+1/2}) at every dt, not to O(dt^2) (measured
  // 8.2e-9 and 5.8e-10 of g = 10 at dt = 2e-3 and 5e-4, against the fast
  // step's 2.3e-2 and 1.5e-3 above).
  for (double dt : {2e-3, 5e-4}) {
    FilamentSystem sys;
    sys.consistent = true;
    sys.flaps.resize(1);
    PetscCall(sys.flaps[0].Init(PETSC_COMM_WORLD, "chain", Straight(n, {0, 0}, {0, -1}), 1e-9, BaseCondition::Hinged,
                                {0, -1}));
    const double g = 10;
    std::vector<std::vector<double>> f(1, std::vector<double>(2 * n, 0.0));
    for (PetscInt k = 0; k < n; ++k) f[0][2 * k + 1] = -g;
    for (int s = 0; s < 5; ++s) PetscCall(sys.Step(PETSC_COMM_WORLD, dt, {Eigen::Vector2d(0, 0)}, f, 0.0, {}));
    double terr = 0;
    for (PetscInt e = 0; e < n - 1; ++e)
      terr = std::fmax(terr, std::fabs(sys.flaps[0].T[e] - g * (1 - (e + 0.5) / (n - 1))));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "hanging chain at rest, consistent step, dt = %g: |T - g(1-s)| = %.3e\n",
                          dt, terr));
    RF_CHECK(terr < 1e-8 * g);
  }
  // A bent cantilever: edges keep their length.
  {
    FilamentSystem sys;
    sys.flaps.resize(1);
    std::vector<double> X(2 * n, 0.0);
    for (PetscInt e = 0; e < n - 1; ++e) {
      const double th = 0.8 * std::sin(3.0 * e / (n - 1));
      X[2 * e + 2] = X[2 * e] + std::cos(th) / (n - 1);
      X[2 * e + 3] = X[2 * e + 1] + std::sin(th) / (n - 1);
    }
    PetscCall(sys.flaps[0].Init(PETSC_COMM_WORLD, "bent", X, 0.05, BaseCondition::Clamped, {1, 0}));
    std::vector<std::vector<double>> f(1, std::vector<double>(2 * n, 0.0));
    for (PetscInt k = 0; k < n; ++k) f[0][2 * k] = 3.0 * std::sin(7.0 * k / n);
    double worst = 0;
    for (int s = 0; s < 50; ++s) {
      PetscCall(sys.Step(PETSC_COMM_WORLD, 2e-3, {Eigen::Vector2d(0.01 * s * 2e-3, 0)}, f, 0.0, {}));
      worst = std::fmax(worst, sys.flaps[0].LengthError());
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "bent cantilever, 50 steps: max |X_s.X_s - 1| = %.2e (projection %d iterations)\n",
                          worst, (int)sys.last_iterations));
    RF_CHECK(worst < 1e-10);
  }
  // Tip spring: two vertical chains, tips pulled apart, then pushed together.
  for (bool consistent : {false, true})
  for (double k : {1e4, 0.0}) {
    for (double push : {1.0, -1.0}) {
      FilamentSystem sys;
      sys.consistent = consistent;
      sys.flaps.resize(2);
      PetscCall(sys.flaps[0].Init(PETSC_COMM_WORLD, "left", Straight(n, {0, 0}, {0, -1}), 1e-2, BaseCondition::Hinged,
                                  {0, -1}));
      PetscCall(sys.flaps[1].Init(PETSC_COMM_WORLD, "right", Straight(n, {0.5, 0}, {0, -1}), 1e-2,
                                  BaseCondition::Hinged, {0, -1}));
      sys.spring.enabled = true;
      sys.spring.rest = 0.5;
      sys.spring.stiffness = k;
      std::vector<std::vector<double>> f(2, std::vector<double>(2 * n, 0.0));
      for (PetscInt m = 0; m < n; ++m) {
        f[0][2 * m] = -push;  // push = 1: apart
        f[1][2 * m] = push;
        f[0][2 * m + 1] = f[1][2 * m + 1] = -1.0;
      }
      // Pulled apart: 2000 damped steps reach the static state. Pushed together:
      // 100 steps, before the chains (without contact) pass through each other.
      for (int s = 0; s < (push > 0 ? 2000 : 100); ++s)
        PetscCall(sys.Step(PETSC_COMM_WORLD, 5e-3, {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.5, 0)}, f, 2.0, {}));
      const double d = sys.TipDistance(), lam = sys.spring.lambda;
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "tip spring k = %g, %s: |d| - Delta = %.3e, lambda = %.4f, lambda/k = %.3e\n",
                            k, push > 0 ? "pulled apart" : "pushed together", d - 0.5, lam, k > 0 ? lam / k : 0.0));
      if (push > 0) {
        RF_CHECK(lam > 0);
        if (k > 0) RF_CHECK_NEAR(d - 0.5, lam / k, 1e-10);
        else RF_CHECK_NEAR(d, 0.5, 1e-10);
      } else {
        RF_CHECK(lam == 0.0);
        RF_CHECK(d < 0.5);
      }
    }
  }
  // LinearResponse against central differences of Step(), two clamped flaps
  // as in the retina case (60 points, gamma = 0.0516), dt = 1.25e-4, the tip
  // spring slack, taut, and taut under a pull of 4000. Without the constraints' part (PredictResponse
  // alone) the error is of order one.
  for (double pull : {0.0, 40.0, 4000.0}) {
    const double ct = 5.0 / 6, st = std::sqrt(1 - ct * ct), gap = 1.0 / 3;
    FilamentSystem sys;
    sys.consistent = true;
    sys.flaps.resize(2);
    PetscCall(sys.flaps[0].Init(PETSC_COMM_WORLD, "left", Straight(n, {-gap / 2 - ct, 0}, {ct, st}), 0.0516,
                                BaseCondition::Clamped, {ct, st}));
    PetscCall(sys.flaps[1].Init(PETSC_COMM_WORLD, "right", Straight(n, {gap / 2 + ct, 0}, {-ct, st}), 0.0516,
                                BaseCondition::Clamped, {-ct, st}));
    sys.spring.enabled = true;
    sys.spring.rest = gap;
    sys.spring.stiffness = 1e4;
    const double dt = 1.25e-4;
    const std::vector<Eigen::Vector2d> bases = {sys.flaps[0].Node(sys.flaps[0].X, 0), sys.flaps[1].Node(sys.flaps[1].X, 0)};
    std::vector<std::vector<double>> f(2, std::vector<double>(2 * n, 0.0)), da(2, std::vector<double>(2 * n, 0.0));
    for (PetscInt k = 0; k < n; ++k) {
      const double s = (double)k / (n - 1);
      f[0][2 * k] = -pull * s + 3 * std::sin(5 * s);
      f[1][2 * k] = pull * s + 2 * std::cos(4 * s);
      f[0][2 * k + 1] = f[1][2 * k + 1] = -5 * s;
      da[0][2 * k] = std::sin(9 * s + 1);
      da[0][2 * k + 1] = std::cos(7 * s);
      da[1][2 * k] = s * s;
      da[1][2 * k + 1] = std::sin(11 * s);
    }
    for (int s = 0; s < 200; ++s) PetscCall(sys.Step(PETSC_COMM_WORLD, dt, bases, f, 0.0, {}));
    auto velocity_with = [&](double e, std::vector<std::vector<double>> *v) -> PetscErrorCode {
      PetscFunctionBeginUser;
      std::vector<std::vector<double>> fe = f;
      for (int i = 0; i < 2; ++i)
        for (PetscInt m = 0; m < 2 * n; ++m) fe[i][m] += e * da[i][m];
      PetscCall(sys.Step(PETSC_COMM_WORLD, dt, bases, fe, 0.0, {}, false));
      v->assign(2, {});
      for (int i = 0; i < 2; ++i) (*v)[i] = sys.flaps[i].TrialVelocity(dt);
      PetscFunctionReturn(PETSC_SUCCESS);
    };
    const double e = 1e-1;
    std::vector<std::vector<double>> vp, vm, dV, dYp;
    PetscCall(velocity_with(e, &vp));
    PetscCall(velocity_with(-e, &vm));
    PetscCall(velocity_with(0.0, &dYp));  // the iterate the linearisation is taken about
    const bool taut = sys.spring.active;
    PetscCall(sys.LinearResponse(da, &dV));
    double err = 0, ref = 0, unconstrained = 0;
    for (int i = 0; i < 2; ++i) {
      std::vector<double> dp;
      sys.flaps[i].PredictResponse(da[i], &dp);
      const double a = sys.flaps[i].VelocityFactor();
      for (PetscInt m = 0; m < 2 * n; ++m) {
        const double fd = (vp[i][m] - vm[i][m]) / (2 * e);
        err = std::fmax(err, std::fabs(dV[i][m] - fd));
        ref = std::fmax(ref, std::fabs(fd));
        unconstrained = std::fmax(unconstrained, std::fabs(a * dp[m] - fd));
      }
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "linear response, spring %s: max |dV - central difference| = %.2e of %.2e (without the "
                          "constraints %.2e)\n",
                          taut ? "taut" : "slack", err, ref, unconstrained));
    RF_CHECK(taut == (pull > 0));
    // Measured 6.9e-8, 7.3e-8 and 1.2e-7 of the response (tensions of about
    // 2000 at the pull of 4000, c T / ds^2 about 0.1): the difference's own
    // roundoff (10 times larger at e = 1e-2, 100 at 1e-3), the derivative
    // being exact. The fast step's (the Gauss-Newton iterates' path, deleted
    // on 2026-12-22) was 8.5e-7, 1.6e-4 and 2.1e-2 off.
    RF_CHECK(err < 1e-6 * ref);
    RF_CHECK(unconstrained > 0.5 * ref);
    // The batched response (K right sides at once, the constraint coupling's
    // preconditioner): each column as when solved alone (the single response
    // is the batch of one, checked above against the differences), to
    // round-off, for da, -3 da and unit changes of a node's x and y.
    const PetscInt rows = 4 * n;
    Eigen::MatrixXd DA = Eigen::MatrixXd::Zero(rows, 4), DV;
    for (int i = 0; i < 2; ++i)
      for (PetscInt m = 0; m < 2 * n; ++m) {
        DA(2 * n * i + m, 0) = da[i][m];
        DA(2 * n * i + m, 1) = -3 * da[i][m];
      }
    DA(2 * n + 2 * (n / 2), 2) = 1.0;
    DA(2 * (n - 1) + 1, 3) = 1.0;
    PetscCall(sys.LinearResponse(DA, &DV));
    double berr = 0, bref = 0;
    for (int c = 0; c < 4; ++c) {
      std::vector<std::vector<double>> dac(2, std::vector<double>(2 * n)), dVc;
      for (int i = 0; i < 2; ++i)
        for (PetscInt m = 0; m < 2 * n; ++m) dac[i][m] = DA(2 * n * i + m, c);
      PetscCall(sys.LinearResponse(dac, &dVc));
      for (int i = 0; i < 2; ++i)
        for (PetscInt m = 0; m < 2 * n; ++m) {
          berr = std::fmax(berr, std::fabs(DV(2 * n * i + m, c) - dVc[i][m]));
          bref = std::fmax(bref, std::fabs(dVc[i][m]));
        }
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "batched linear response: max |difference| = %.2e of %.2e\n", berr, bref));
    RF_CHECK(bref > 0 && berr <= 1e-13 * bref);
  }
  {
    // A block-tridiagonal matrix of the consistent step's kind (each block a
    // saddle point: a zero diagonal entry in its constraint row) and random
    // couplings: the block elimination against Eigen's SparseLU.
    std::mt19937 gen(7);
    std::uniform_real_distribution<double> u(-1, 1);
    BlockTridiagonal A;
    const int nb = 40;
    A.Resize(nb);
    for (int b = 0; b < nb; ++b)
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          const int row = 4 * b + i;
          if (!(i == 2 && j == 2)) A.Add(row, 4 * b + j, (i == j ? 3.0 : 0.0) + u(gen));
          if (b > 0) A.Add(row, 4 * (b - 1) + j, 0.3 * u(gen));
          if (b + 1 < nb) A.Add(row, 4 * (b + 1) + j, 0.3 * u(gen));
        }
    const Eigen::SparseMatrix<double> S = A.ToSparse();
    Eigen::VectorXd rhs(A.Size());
    for (int k = 0; k < A.Size(); ++k) rhs[k] = u(gen);
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(S);
    const Eigen::VectorXd x_ref = lu.solve(rhs);
    RF_CHECK(A.Factor());
    Eigen::VectorXd x = rhs;
    A.Solve(&x);
    const double err = (x - x_ref).lpNorm<Eigen::Infinity>(), res = (S * x - rhs).lpNorm<Eigen::Infinity>();
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "block-tridiagonal solve, %d blocks: |x - x_SparseLU| = %.2e of %.2e, residual %.2e\n", nb,
                          err, x_ref.lpNorm<Eigen::Infinity>(), res));
    RF_CHECK(err < 1e-12 * x_ref.lpNorm<Eigen::Infinity>());
    RF_CHECK(res < 1e-12 * rhs.lpNorm<Eigen::Infinity>());
    // A zero block row: singular, refused.
    BlockTridiagonal B;
    B.Resize(3);
    for (int k = 0; k < 12; ++k)
      if (k / 4 != 1) B.Add(k, k, 1.0);
    RF_CHECK(!B.Factor());
  }
  {
    // Two flaps of 3 points, weights (1/4, 1/2, 1/4); slips |U - V| of
    // (0, 0.3, 0.4) and (0.5, 0, 0.1): max 0.5, free ends max(0.4, 0.1),
    // RMS^2 = (0.5 0.09 + 0.25 0.16 + 0.25 0.25 + 0.25 0.01) / 2; the largest
    // at the second flap's base (s = 0), the first flap's alone at its free end.
    const std::vector<double> w = {0.25, 0.5, 0.25};
    const std::vector<double> U1 = {1, 1, 0.3, 0, 0, 0.4}, V1 = {1, 1, 0, 0, 0, 0};
    const std::vector<double> U2 = {0.3, 0.4, 0, 0, 0, 0}, V2 = {0, 0, 0, 0, 0.06, 0.08};
    SlipStats st;
    st.Add(U1.data(), V1, w);
    st.Add(U2.data(), V2, w);
    RF_CHECK_NEAR(st.max, 0.5, 1e-15);
    RF_CHECK(st.max_body == 1);
    RF_CHECK_NEAR(st.max_s, 0.0, 1e-15);
    RF_CHECK_NEAR(st.tip, 0.4, 1e-15);
    RF_CHECK_NEAR(st.Rms(), std::sqrt((0.5 * 0.09 + 0.25 * 0.16 + 0.25 * 0.25 + 0.25 * 0.01) / 2.0), 1e-15);
    SlipStats one;
    one.Add(U1.data(), V1, w);
    RF_CHECK_NEAR(one.max, 0.4, 1e-15);
    RF_CHECK(one.max_body == 0);
    RF_CHECK_NEAR(one.max_s, 1.0, 1e-15);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestFilament)
