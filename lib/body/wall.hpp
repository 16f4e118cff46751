// The eye wall: a rigid immersed boundary (flat at y = y_w, with the buckle of
// body/buckle.hpp centred at x_c) translating in its own plane,
//     X_w(s, t) = X_w0(s) + (X_p(t), 0),   X_p(t) = A sin(2 pi t / T).
// Its Lagrangian points are spaced evenly in arc length, about -wall_spacing x dx
// apart, over the whole periodic length of the domain; each carries the
// Lagrangian weight ds (its share of the arc length). The fluid below the wall
// is fictitious (MODEL.md section 1).
#pragma once

#include <vector>

#include "body/buckle.hpp"
#include "grid/staggered_grid.hpp"
#include "io/checkpoint.hpp"
#include "io/json.hpp"
#include "physics/parameters.hpp"

namespace rf {

// How the eye wall is discretised (-wall_treatment; MODEL.md section 10):
//   Boundary  the flow is solved in the frame translating with the wall; the
//             flat wall is the domain's no-slip bottom (y' = 0) and only the
//             buckle carries Lagrangian points, at rest in that frame;
//   Immersed  the paper's scheme: the whole wall (flat part and buckle) is an
//             immersed boundary at y_w in the lab frame, fluid on both sides.
enum class WallTreatment { Boundary, Immersed };
const char *WallTreatmentName(WallTreatment w);

struct WallOptions {
  WallTreatment treatment = WallTreatment::Immersed;  // -wall_treatment
  double y_wall = 0.1;            // -wall_y
  double spacing = 1.0;           // -wall_spacing, in units of dx
  double buckle_height = 0;       // -buckle_height (units of L)
  double buckle_radius = 0;       // -buckle_radius (0: Table 1 / chord formula)
  double fillet_ratio = 5.0 / 16; // -buckle_fillet_ratio
  double buckle_center = -1;      // -buckle_center (default: the middle of the domain)
  PetscInt forcing_iterations = 3;   // -wall_forcing_iterations
  // read_buckle: whether the case lets the user set a buckle.
  PetscErrorCode SetFromOptions(MPI_Comm comm, bool read_buckle);
};

class Wall {
 public:
  // Builds the shape and the points; checks that the wall with its buckle fits
  // the grid's uniform band with the kernel's support (half width hw cells).
  PetscErrorCode Create(MPI_Comm comm, const WallOptions &opt, const PhysicalParameters &phys,
                        const StaggeredGrid &g, double kernel_half_width);

  PetscInt Points() const { return (PetscInt)ds.size(); }
  // Whether the flow is solved in the wall's frame (-wall_treatment boundary).
  bool InWallFrame() const { return options.treatment == WallTreatment::Boundary; }
  double Displacement(double t) const { return phys_.WallDisplacement(t); }
  double Velocity(double t) const { return phys_.WallVelocity(t); }
  double Acceleration(double t) const { return phys_.WallAcceleration(t); }
  // Point positions at time t (2N interleaved).
  void Positions(double t, std::vector<double> *xy) const;
  // Height of the wall surface under x at time t (x periodic).
  double SurfaceHeight(double x, double t) const;
  // Height of the surface above the flat wall level under x at time t (the bump).
  double BumpHeight(double x, double t) const;
  JsonObject ToJson() const;
  void SaveState(StateBag *bag) const;
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag);

  WallOptions options;
  Buckle buckle;
  double x_c = 0, lx = 0;
  std::vector<double> X0;      // reference positions (t = 0), 2N
  std::vector<double> ds;      // Lagrangian weights, N
  std::vector<double> force;   // last force per unit length on the fluid, 2N
  double arc_length = 0;
  // Slip max |U_ib - U_wall| / U after the projection: the last measured, the
  // largest over the run (the impulsive start included) and the largest after
  // the first period of the wall motion (-1 until then).
  double slip_last = 0, slip_max = 0, slip_max_after_first_period = -1;
  double Period() const { return phys_.period; }

 private:
  PhysicalParameters phys_;
  double Wrap(double xi) const;  // into [-lx/2, lx/2)
};

}  // namespace rf
