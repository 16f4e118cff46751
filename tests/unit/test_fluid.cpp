// The fluid solver's response to a body force, against exact answers:
//  * a uniform force fx on fluid at rest accelerates it uniformly: u = fx t,
//    v = 0, no pressure (every step exact to round-off);
//  * a force that is a discrete gradient, f = G(phi), is balanced entirely by
//    the pressure: the velocity stays zero and p = phi (up to a constant);
//  * -pressure_in_predictor: the velocity a body force sees between Predict()
//    and Project() holds -dt G p^n, so that with the gradient force u* + dt f
//    is already the final velocity (zero); and for a given force the step is
//    the same with and without it (u, v, p to round-off);
//  * the frame's impulse (AddUniformImpulse): fluid at rest in the lab frame,
//    seen from a frame moving with U(t) (u' = -U(0), free-slip walls), stays at
//    rest, u' + U(t) = 0 after every step, whatever the steps;
//  * ProjectField told the rows its field lives in gives the same result to
//    the bit as untold (at the wall, the top, across the ranks' boundary).
#include <cmath>

#include "fluid/fluid_solver.hpp"
#include "testing.hpp"

using namespace rf;

static PetscErrorCode TestFluid() {
  PetscFunctionBeginUser;
  GridSpec spec;  // the paper's grid, coarsened
  spec.nx = 60;
  spec.ny_uniform = 15;
  StaggeredGrid g;
  PetscCall(g.Create(PETSC_COMM_WORLD, spec));
  {
    FluidSolver fs;
    PetscCall(fs.Create(g, 100.0));
    PetscCall(KSPSetTolerances(fs.pressure.ksp, 1e-12, 1e-14, PETSC_DEFAULT, 200));
    Vec fx, fy;
    PetscCall(VecDuplicate(fs.u, &fx));
    PetscCall(VecDuplicate(fs.u, &fy));
    PetscCall(VecSet(fx, 0.7));
    PetscCall(VecSet(fy, 0.0));
    const double dt = 0.01;
    for (int n = 1; n <= 10; ++n) {
      PetscCall(fs.Predict(dt));
      PetscCall(fs.AddBodyForce(dt, fx, fy));
      PetscCall(fs.Project(dt));
    }
    PetscReal umin, umax, vmax, pmax;
    PetscCall(VecMin(fs.u, nullptr, &umin));
    PetscCall(VecMax(fs.u, nullptr, &umax));
    PetscCall(VecNorm(fs.v, NORM_INFINITY, &vmax));
    PetscCall(VecNorm(fs.p, NORM_INFINITY, &pmax));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "uniform force: u in [%.15f, %.15f] (exact 0.07), |v| %.2e, |p| %.2e\n",
                          (double)umin, (double)umax, (double)vmax, (double)pmax));
    RF_CHECK_NEAR(umin, 0.07, 1e-13);
    RF_CHECK_NEAR(umax, 0.07, 1e-13);
    RF_CHECK(vmax <= 1e-12);
    RF_CHECK(pmax <= 1e-10);
    PetscCall(VecDestroy(&fx));
    PetscCall(VecDestroy(&fy));
  }
  {
    FluidSolver fs;
    PetscCall(fs.Create(g, 100.0));
    PetscCall(KSPSetTolerances(fs.pressure.ksp, 1e-12, 1e-14, PETSC_DEFAULT, 200));
    // phi = cos(2 pi x / lx) cos(pi y / ly); f = -G(phi) (so that p = -phi... sign: u* = dt f,
    // D u* = -dt D G phi, p solves D G p = D u*/dt = -D G phi, so p = -phi + const).
    Vec phi, phil, fx, fy;
    PetscCall(VecDuplicate(fs.u, &phi));
    PetscCall(VecDuplicate(fs.u, &fx));
    PetscCall(VecDuplicate(fs.u, &fy));
    PetscCall(DMCreateLocalVector(g.da, &phil));
    PetscScalar **a;
    PetscCall(DMDAVecGetArray(g.da, phi, &a));
    for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
      for (PetscInt i = g.xs; i < g.xs + g.xm; ++i)
        a[j][i] = std::cos(2 * M_PI * g.xc[i] / g.lx) * std::cos(M_PI * g.yc[j] / g.ly);
    PetscCall(DMDAVecRestoreArray(g.da, phi, &a));
    PetscCall(DMGlobalToLocalBegin(g.da, phi, INSERT_VALUES, phil));
    PetscCall(DMGlobalToLocalEnd(g.da, phi, INSERT_VALUES, phil));
    PetscCall(VecSet(fx, 0));
    PetscCall(VecSet(fy, 0));
    PetscCall(SubtractGradient(g, phil, 1.0, fx, fy));  // f = -G(phi)
    const double dt = 0.01;
    for (int n = 1; n <= 5; ++n) {
      PetscCall(fs.Predict(dt));
      PetscCall(fs.AddBodyForce(dt, fx, fy));
      PetscCall(fs.Project(dt));
    }
    PetscReal umax, vmax, perr, pn;
    PetscCall(VecNorm(fs.u, NORM_INFINITY, &umax));
    PetscCall(VecNorm(fs.v, NORM_INFINITY, &vmax));
    PetscCall(VecAXPY(phi, 1.0, fs.p));  // p + phi = const (zero-mean both: 0)
    PetscCall(MatNullSpaceRemove(fs.pressure.nullspace, phi));
    PetscCall(VecNorm(phi, NORM_INFINITY, &perr));
    PetscCall(VecNorm(fs.p, NORM_INFINITY, &pn));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "gradient force: |u| %.2e, |v| %.2e, |p + phi| %.2e (|p| %.3f)\n",
                          (double)umax, (double)vmax, (double)perr, (double)pn));
    RF_CHECK(umax <= 1e-10);
    RF_CHECK(vmax <= 1e-10);
    RF_CHECK(perr <= 1e-9);
    RF_CHECK_NEAR(pn, 1.0, 0.05);

    // What the force sees: u* after Predict(), plus dt f, at the next step.
    for (PetscBool in : {PETSC_TRUE, PETSC_FALSE}) {
      fs.pressure.in_predictor = in;
      PetscCall(fs.Predict(dt));
      PetscCall(VecAXPY(fs.u_star, dt, fx));
      PetscCall(VecAXPY(fs.v_star, dt, fy));
      PetscReal seen;
      PetscCall(VecNorm(fs.u_star, NORM_INFINITY, &umax));
      PetscCall(VecNorm(fs.v_star, NORM_INFINITY, &vmax));
      seen = std::fmax(umax, vmax);
      PetscCall(fs.Project(dt));
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "gradient force, in_predictor %d: |u* + dt f| %.2e\n", (int)in,
                            (double)seen));
      if (in) RF_CHECK(seen <= 1e-10);
      else RF_CHECK_GE(seen, 1e-3);  // dt |G phi| = O(1e-3): the force would see a velocity it does not leave
    }

    // The same step with and without it: a force with a rotational part,
    // several steps, from rest.
    FluidSolver fa, fb;
    PetscCall(fa.Create(g, 100.0));
    PetscCall(fb.Create(g, 100.0));
    fa.pressure.in_predictor = PETSC_TRUE;
    fb.pressure.in_predictor = PETSC_FALSE;
    for (FluidSolver *f : {&fa, &fb}) PetscCall(KSPSetTolerances(f->pressure.ksp, 1e-12, 1e-14, PETSC_DEFAULT, 200));
    PetscScalar **ax;
    PetscCall(DMDAVecGetArray(g.da, fx, &ax));
    for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
      for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) ax[j][i] += std::sin(M_PI * g.yc[j] / g.ly);
    PetscCall(DMDAVecRestoreArray(g.da, fx, &ax));
    for (int n = 1; n <= 5; ++n)
      for (FluidSolver *f : {&fa, &fb}) {
        PetscCall(f->Predict(dt));
        PetscCall(f->AddBodyForce(dt, fx, fy));
        PetscCall(f->Project(dt));
      }
    PetscReal du, dv, dp, un;
    PetscCall(VecNorm(fa.u, NORM_INFINITY, &un));
    PetscCall(VecAXPY(fa.u, -1.0, fb.u));
    PetscCall(VecAXPY(fa.v, -1.0, fb.v));
    PetscCall(VecAXPY(fa.p, -1.0, fb.p));
    PetscCall(MatNullSpaceRemove(fa.pressure.nullspace, fa.p));
    PetscCall(VecNorm(fa.u, NORM_INFINITY, &du));
    PetscCall(VecNorm(fa.v, NORM_INFINITY, &dv));
    PetscCall(VecNorm(fa.p, NORM_INFINITY, &dp));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "with and without in_predictor: |du| %.2e |dv| %.2e |dp| %.2e (|u| %.3f)\n",
                          (double)du, (double)dv, (double)dp, (double)un));
    RF_CHECK(un >= 0.01);
    RF_CHECK(du <= 1e-10);
    RF_CHECK(dv <= 1e-10);
    RF_CHECK(dp <= 1e-8);
    Vec *vecs[] = {&phi, &phil, &fx, &fy};
    for (Vec *x : vecs) PetscCall(VecDestroy(x));
  }
  {
    // ProjectField of a field zero outside rows [j0, j1), told those rows,
    // against the same field untold: the same to the bit (at the wall, at the
    // top, and across the ranks' boundary on 2 ranks: the general path).
    FluidSolver fs;
    PetscCall(fs.Create(g, 100.0));
    Vec du, dv, eu, ev;
    PetscCall(VecDuplicate(fs.u, &du));
    PetscCall(VecDuplicate(fs.u, &dv));
    PetscCall(VecDuplicate(fs.u, &eu));
    PetscCall(VecDuplicate(fs.u, &ev));
    const PetscInt ny = g.ny;
    const PetscInt bands[][2] = {{0, 4}, {2, 7}, {ny - 3, ny}, {ny / 2 - 3, ny / 2 + 3}, {0, 0}};
    double diff = 0;
    for (const auto &band : bands) {
      for (Vec w : {du, dv}) {
        PetscScalar **a;
        PetscCall(DMDAVecGetArray(g.da, w, &a));
        for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
          for (PetscInt i = g.xs; i < g.xs + g.xm; ++i)
            a[j][i] = (j >= band[0] && j < band[1]) ? std::sin(3.1 * i + 7.7 * j + (w == du)) : 0.0;
        PetscCall(DMDAVecRestoreArray(g.da, w, &a));
      }
      PetscCall(VecCopy(du, eu));
      PetscCall(VecCopy(dv, ev));
      PetscCall(fs.ProjectField(du, dv));
      PetscCall(fs.ProjectField(eu, ev, band[0], band[1]));
      PetscCall(VecAXPY(eu, -1.0, du));
      PetscCall(VecAXPY(ev, -1.0, dv));
      PetscReal a, b;
      PetscCall(VecNorm(eu, NORM_INFINITY, &a));
      PetscCall(VecNorm(ev, NORM_INFINITY, &b));
      diff = std::fmax(diff, std::fmax(a, b));
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "ProjectField told the rows of its field against untold: max |difference| %.1e\n",
                          diff));
    RF_CHECK(diff == 0.0);
    for (Vec *x : {&du, &dv, &eu, &ev}) PetscCall(VecDestroy(x));
  }
  {
    FluidSolver fs;
    PetscCall(fs.Create(g, 100.0));
    PetscCall(KSPSetTolerances(fs.pressure.ksp, 1e-12, 1e-14, PETSC_DEFAULT, 200));
    auto U = [](double t) { return std::cos(2.0 * t) + 0.3 * std::sin(5.0 * t); };
    PetscCall(VecSet(fs.u, -U(0.0)));
    double t = 0, worst = 0;
    const double steps[] = {0.01, 0.02, 0.013, 0.02, 0.017, 0.01, 0.03, 0.02};
    for (double h : steps) {
      PetscCall(fs.Predict(h));
      PetscCall(fs.AddUniformImpulse(-(U(t + h) - U(t))));
      PetscCall(fs.Project(h));
      t += h;
      PetscReal umin, umax;
      PetscCall(VecMin(fs.u, nullptr, &umin));
      PetscCall(VecMax(fs.u, nullptr, &umax));
      worst = std::fmax(worst, std::fmax(std::fabs(umin + U(t)), std::fabs(umax + U(t))));
    }
    PetscReal vmax;
    PetscCall(VecNorm(fs.v, NORM_INFINITY, &vmax));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "frame impulse: max |u' + U(t)| over the steps %.2e, |v| %.2e\n", worst,
                          (double)vmax));
    RF_CHECK(worst <= 1e-13);
    RF_CHECK(vmax <= 1e-12);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestFluid)
