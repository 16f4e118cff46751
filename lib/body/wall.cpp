#include "body/wall.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace rf {

namespace {

// The bump's profile b(xi) over [a, b] by arc length: a fine table of xi and
// of the exact curve's arc length s(xi), inverted by linear interpolation.
class ArcTable {
 public:
  ArcTable(const Buckle &buckle, double a, double b) : xi_(kM + 1), s_(kM + 1) {
    for (int m = 0; m <= kM; ++m) xi_[m] = a + (b - a) * m / kM;
    s_[0] = 0;
    for (int m = 1; m <= kM; ++m) {
      const double dxm = xi_[m] - xi_[m - 1], dym = buckle.Height(xi_[m]) - buckle.Height(xi_[m - 1]);
      s_[m] = s_[m - 1] + std::sqrt(dxm * dxm + dym * dym);
    }
  }
  double Length() const { return s_[kM]; }
  // The xi at arc length target from a.
  double XiAt(double target) const {
    const int m = (int)(std::upper_bound(s_.begin(), s_.end(), target) - s_.begin());
    const int m1 = std::min(std::max(m, 1), kM);
    const double f = (target - s_[m1 - 1]) / (s_[m1] - s_[m1 - 1]);
    return xi_[m1 - 1] + f * (xi_[m1] - xi_[m1 - 1]);
  }

 private:
  static constexpr int kM = 200000;
  std::vector<double> xi_, s_;
};

}  // namespace

const char *WallTreatmentName(WallTreatment w) { return w == WallTreatment::Boundary ? "boundary" : "immersed"; }

PetscErrorCode WallOptions::SetFromOptions(MPI_Comm comm, bool read_buckle) {
  PetscFunctionBeginUser;
  PetscBool y_set = PETSC_FALSE;
  PetscOptionsBegin(comm, nullptr, "Eye wall", nullptr);
  char name[64];
  PetscBool set = PETSC_FALSE;
  PetscCall(PetscStrncpy(name, WallTreatmentName(treatment), sizeof(name)));
  PetscCall(PetscOptionsString("-wall_treatment",
                               "The wall as the no-slip boundary of the flow in its own frame (boundary) or as an "
                               "immersed boundary in the lab frame, the paper's scheme (immersed)",
                               "docs/OPTIONS.md", name, name, sizeof(name), &set));
  if (set) {
    std::string v(name);
    PetscCheck(v == "boundary" || v == "immersed", comm, kErrInput,
               "-wall_treatment '%s' is not known; the choices are: boundary, immersed", name);
    treatment = v == "boundary" ? WallTreatment::Boundary : WallTreatment::Immersed;
  }
  PetscCall(PetscOptionsReal("-wall_y", "Height of the flat wall above the bottom of the domain (immersed wall)",
                             "docs/OPTIONS.md", y_wall, &y_wall, &y_set));
  PetscCall(PetscOptionsReal("-wall_spacing", "Spacing of the wall's Lagrangian points, in units of dx", "docs/OPTIONS.md",
                             spacing, &spacing, nullptr));
  PetscCall(PetscOptionsReal("-wall_point_min_height",
                             "Least height above the flat wall of the buckle's Lagrangian points, in units of dy "
                             "(-wall_treatment boundary: lower points are dropped)",
                             "docs/OPTIONS.md", point_min_height, &point_min_height, nullptr));
  PetscCall(PetscOptionsInt("-wall_forcing_iterations",
                            "Direct-forcing iterations per step (each one interpolation and one spreading)", "docs/OPTIONS.md",
                            forcing_iterations, &forcing_iterations, nullptr));
  if (read_buckle) {
    PetscCall(PetscOptionsReal("-buckle_height", "Buckle height H in units of L (0: flat wall)", "docs/OPTIONS.md",
                               buckle_height, &buckle_height, nullptr));
    PetscCall(PetscOptionsReal("-buckle_radius", "Radius R0 of the buckle's arc (0: Table 1 / chord formula)", "docs/OPTIONS.md",
                               buckle_radius, &buckle_radius, nullptr));
    PetscCall(PetscOptionsReal("-buckle_fillet_ratio", "Fillet radius over R0", "docs/OPTIONS.md", fillet_ratio,
                               &fillet_ratio, nullptr));
    PetscCall(PetscOptionsReal("-buckle_center", "x of the buckle's centre at t = 0 (-1: middle of the domain)",
                               "docs/OPTIONS.md", buckle_center, &buckle_center, nullptr));
  }
  PetscOptionsEnd();
  if (treatment == WallTreatment::Boundary) {
    PetscCheck(!y_set, comm, kErrInput,
               "-wall_y is not used with -wall_treatment boundary: the flat wall is then the bottom of the domain, "
               "y = 0 (the flow is solved in the wall's frame); remove -wall_y, or use -wall_treatment immersed");
    y_wall = 0;
  }
  PetscCheck(point_min_height >= 0, comm, kErrInput, "-wall_point_min_height must be >= 0 (got %g)",
             point_min_height);
  PetscCheck(spacing > 0.2 && spacing <= 2.0, comm, kErrInput,
             "-wall_spacing must lie in (0.2, 2] grid cells (got %g)", spacing);
  PetscCheck(forcing_iterations >= 0, comm, kErrInput, "-wall_forcing_iterations must be >= 0 (got %" PetscInt_FMT ")",
             forcing_iterations);
  PetscFunctionReturn(PETSC_SUCCESS);
}

double Wall::Wrap(double xi) const { return xi - lx * std::floor(xi / lx + 0.5); }

PetscErrorCode Wall::Create(MPI_Comm comm, const WallOptions &opt, const PhysicalParameters &phys,
                            const StaggeredGrid &g, double hw) {
  PetscFunctionBeginUser;
  options = opt;
  phys_ = phys;
  lx = g.lx;
  const bool boundary = InWallFrame();
  if (boundary) options.y_wall = 0;  // the flat wall is the domain's bottom
  PetscCheck(g.no_slip_bottom == boundary, comm, PETSC_ERR_ORDER,
             "-wall_treatment %s needs a grid whose bottom is %s (the case sets GridSpec::no_slip_bottom)",
             WallTreatmentName(options.treatment), boundary ? "a no-slip wall" : "free slip");
  x_c = opt.buckle_center >= 0 ? opt.buckle_center : 0.5 * g.lx;
  PetscCheck(x_c <= g.lx, comm, kErrInput, "-buckle_center %g lies outside the domain [0, %g]", x_c, (double)g.lx);
  PetscCall(Buckle::Make(comm, opt.buckle_height, opt.buckle_radius, opt.fillet_ratio, &buckle));
  if (opt.buckle_height > 1.0 / 6 + 1e-12)
    PetscCall(PetscPrintf(comm,
                          "WARNING: -buckle_height %g exceeds L/6: the paper found that the flaps touch the buckle "
                          "there, and the model has no contact\n",
                          opt.buckle_height));
  PetscCheck(buckle.Length() < g.lx, comm, kErrInput, "the buckle (length %g) does not fit the domain (length %g)",
             buckle.Length(), (double)g.lx);
  PetscCheck(boundary || opt.y_wall - hw * g.dy > 0, comm, kErrInput,
             "-wall_y %g is too low: the kernel's support (%g cells) would reach the bottom of the domain", opt.y_wall, hw);
  const double top = options.y_wall + buckle.H + hw * g.dy;
  PetscCheck(top <= g.y_uniform, comm, kErrInput,
             "the wall with its buckle (-wall_y %g + -buckle_height %g) and the kernel's support reach y = %g, above "
             "the uniform band of the grid (-grid_y_uniform %g)",
             options.y_wall, buckle.H, top, (double)g.y_uniform);
  if (boundary) {
    PetscCall(CreateBucklePoints(opt, g));
    PetscFunctionReturn(PETSC_SUCCESS);
  }

  // Points evenly spaced in arc length over one period of the profile.
  const ArcTable tab(buckle, -0.5 * lx, 0.5 * lx);
  arc_length = tab.Length();
  const PetscInt n = std::max<PetscInt>(4, (PetscInt)std::lround(arc_length / (opt.spacing * g.dx)));
  const double h = arc_length / n;
  X0.resize(2 * n);
  ds.assign(n, h);
  force.assign(2 * n, 0.0);
  for (PetscInt k = 0; k < n; ++k) {
    const double x = tab.XiAt((k + 0.5) * h);
    X0[2 * k] = x_c + x;
    X0[2 * k + 1] = opt.y_wall + buckle.Height(x);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// -wall_treatment boundary: points over the bump only, spaced spacing x dx in
// arc length, centred in their intervals, kept where the bump is at least
// point_min_height x dy high. The arc length of the flat wall is not counted.
PetscErrorCode Wall::CreateBucklePoints(const WallOptions &opt, const StaggeredGrid &g) {
  PetscFunctionBeginUser;
  X0.clear();
  ds.clear();
  force.clear();
  arc_length = 0;
  if (buckle.H <= 0) PetscFunctionReturn(PETSC_SUCCESS);  // flat: the no-slip bottom is the whole wall
  const ArcTable tab(buckle, -buckle.xi_f, buckle.xi_f);
  arc_length = tab.Length();
  const PetscInt n = std::max<PetscInt>(1, (PetscInt)std::lround(arc_length / (opt.spacing * g.dx)));
  const double h = arc_length / n, hmin = opt.point_min_height * g.dy;
  for (PetscInt k = 0; k < n; ++k) {
    const double x = tab.XiAt((k + 0.5) * h);
    const double y = buckle.Height(x);
    if (y < hmin) continue;
    X0.push_back(x_c + x);
    X0.push_back(y);
    ds.push_back(h);
  }
  force.assign(X0.size(), 0.0);
  PetscFunctionReturn(PETSC_SUCCESS);
}

void Wall::Positions(double t, std::vector<double> *xy) const {
  const double xp = ShapeOffset(t);
  xy->resize(X0.size());
  for (size_t k = 0; k < X0.size() / 2; ++k) {
    (*xy)[2 * k] = X0[2 * k] + xp;
    (*xy)[2 * k + 1] = X0[2 * k + 1];
  }
}

double Wall::BumpHeight(double x, double t) const { return buckle.Height(Wrap(x - ShapeOffset(t) - x_c)); }

double Wall::SurfaceHeight(double x, double t) const { return options.y_wall + BumpHeight(x, t); }

void Wall::SaveState(StateBag *bag) const {
  bag->Put("wall.force", force);
  bag->Put("wall.slip", {slip_last, slip_max, slip_max_after_first_period});
}

PetscErrorCode Wall::LoadState(MPI_Comm comm, const StateBag &bag) {
  PetscFunctionBeginUser;
  PetscCall(bag.Get(comm, "wall.force", &force));
  PetscCheck(force.size() == X0.size(), comm, kErrInput, "the checkpoint's wall has %d points; the options give %d",
             (int)(force.size() / 2), (int)Points());
  std::vector<double> s;
  PetscCall(bag.Get(comm, "wall.slip", &s));
  slip_last = s[0];
  slip_max = s[1];
  slip_max_after_first_period = s[2];
  PetscFunctionReturn(PETSC_SUCCESS);
}

JsonObject Wall::ToJson() const {
  JsonObject o;
  o.Add("treatment", std::string(WallTreatmentName(options.treatment)));
  o.Add("y_wall", options.y_wall).Add("points", (long long)Points()).Add("ds", ds.empty() ? 0.0 : ds[0]);
  if (InWallFrame()) o.Add("point_min_height_dy", options.point_min_height);
  o.Add("arc_length", arc_length).Add("buckle_height", buckle.H).Add("buckle_R0", buckle.R0);
  o.Add("buckle_fillet_radius", buckle.Rf).Add("buckle_length", buckle.Length()).Add("buckle_center", x_c);
  o.Add("forcing_iterations", (long long)options.forcing_iterations);
  return o;
}

}  // namespace rf
