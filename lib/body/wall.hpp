// The eye wall: rigid, flat with the buckle of body/buckle.hpp centred at x_c,
// translating in its own plane,
//     X_w(s, t) = X_w0(s) + (X_p(t), 0),   X_p(t) = A sin(2 pi t / T),
// discretised one of two ways (-wall_treatment, MODEL.md section 10):
//
//   immersed  (the paper's scheme) the flow is solved in the lab frame and the
//             whole wall is an immersed boundary, flat at y = y_w (-wall_y);
//             its Lagrangian points are spaced evenly in arc length, about
//             -wall_spacing x dx apart, over the whole periodic length of the
//             domain, and move with the wall. The fluid below the wall is
//             fictitious (MODEL.md section 1).
//   boundary  the flow is solved in the frame translating with the wall,
//             x' = x - X_p(t), u' = u - U_w(t) e_x: the flat wall is the
//             domain's no-slip bottom y' = 0 (GridSpec::no_slip_bottom) and the
//             buckle the only immersed part, at rest. Its points are spaced
//             -wall_spacing x dx in arc length over the bump, and only those at
//             least -wall_point_min_height x dy above the flat wall are kept
//             (a point on the flat wall would interpolate the no-slip wall's
//             velocity exactly and add nothing a constraint could hold); a flat
//             wall (H = 0) has none.
//
// Each point carries the Lagrangian weight ds (its share of the arc length).
// Positions, velocities and heights below are in the computational frame (the
// lab frame for immersed, the wall's for boundary); FrameShift() and
// FrameVelocity() take them back to the lab frame (x = x' + FrameShift,
// u = u' + FrameVelocity), both zero for immersed.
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
  WallTreatment treatment = WallTreatment::Boundary;  // -wall_treatment
  double y_wall = 0.1;            // -wall_y (immersed; 0 for boundary)
  double spacing = 1.0;           // -wall_spacing, in units of dx
  double point_min_height = 0.5;  // -wall_point_min_height, in units of dy (boundary)
  double buckle_height = 0;       // -buckle_height (units of L)
  double buckle_radius = 0;       // -buckle_radius (0: Table 1 / chord formula)
  double fillet_ratio = 5.0 / 16; // -buckle_fillet_ratio
  double buckle_center = -1;      // -buckle_center (default: the middle of the domain)
  PetscInt forcing_iterations = 3;   // -wall_forcing_iterations
  // read_buckle: whether the case lets the user set a buckle. With
  // -wall_treatment boundary, y_wall is 0 and -wall_y is an input error.
  PetscErrorCode SetFromOptions(MPI_Comm comm, bool read_buckle);
};

class Wall {
 public:
  // Builds the shape and the points; checks that the wall with its buckle fits
  // the grid's uniform band with the kernel's support (half width hw cells),
  // and that the grid's bottom matches the treatment (no slip for boundary).
  PetscErrorCode Create(MPI_Comm comm, const WallOptions &opt, const PhysicalParameters &phys,
                        const StaggeredGrid &g, double kernel_half_width);

  PetscInt Points() const { return (PetscInt)ds.size(); }
  // The wall's motion in the lab frame: X_p, U_w = dX_p/dt, dU_w/dt.
  double Displacement(double t) const { return phys_.WallDisplacement(t); }
  double Velocity(double t) const { return phys_.WallVelocity(t); }
  double Acceleration(double t) const { return phys_.WallAcceleration(t); }
  // Whether the flow is solved in the wall's frame (-wall_treatment boundary).
  bool InWallFrame() const { return options.treatment == WallTreatment::Boundary; }
  // The computational frame's offset from the lab frame: X_p(t) and U_w(t) in
  // the wall's frame, 0 otherwise (lab x = x' + FrameShift, u = u' + FrameVelocity).
  double FrameShift(double t) const { return InWallFrame() ? Displacement(t) : 0.0; }
  double FrameVelocity(double t) const { return InWallFrame() ? Velocity(t) : 0.0; }
  // Point positions at time t in the computational frame (2N interleaved):
  // X0 + (X_p(t), 0) for immersed, X0 (at rest) for boundary.
  void Positions(double t, std::vector<double> *xy) const;
  // The points' x velocity in the computational frame: U_w(t) for immersed,
  // 0 for boundary (their y velocity is 0).
  double PointVelocity(double t) const { return Velocity(t) - FrameVelocity(t); }
  // Height of the wall surface under x at time t (x periodic), computational frame.
  double SurfaceHeight(double x, double t) const;
  // Height of the surface above the flat wall level under x at time t (the bump),
  // computational frame.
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
  double arc_length = 0;       // of the points' curve: one period of the wall (immersed), the bump (boundary)
  // Slip max |U_ib - U_wall| / U after the projection: the last measured, the
  // largest over the run (the impulsive start included) and the largest after
  // the first period of the wall motion (-1 until then).
  double slip_last = 0, slip_max = 0, slip_max_after_first_period = -1;
  double Period() const { return phys_.period; }

 private:
  PhysicalParameters phys_;
  double Wrap(double xi) const;  // into [-lx/2, lx/2)
  PetscErrorCode CreateBucklePoints(const WallOptions &opt, const StaggeredGrid &g);
  // x offset of the wall's shape in the computational frame: X_p(t) for
  // immersed, 0 for boundary.
  double ShapeOffset(double t) const { return Displacement(t) - FrameShift(t); }
};

}  // namespace rf
