// An inextensible Euler-Bernoulli filament (a retinal flap), in the paper's
// scaling (unit line density of the excess mass rho_1, lengths by L):
//     X_tt = (T X_s)_s - gamma X_ssss + f,      X_s . X_s = 1,
// s in [0, 1], f the external acceleration (-F of the fluid coupling, gravity,
// damping) and, at s = 1, the tip force. Huang, Shin & Sung (2007, J. Comput.
// Phys. 226, 2206-2228, doi:10.1016/j.jcp.2007.07.002) give the model; the time
// stepping here is semi-implicit so that dt is not bounded by gamma / ds^4:
//
// Discretisation. Nodes X_k at s_k = k ds, k = 0 .. n-1, ds = 1/(n-1); tension T_e
// on the edges (half nodes) e = 0 .. n-2. Node 0 is the base (prescribed); the
// free-end node carries half the mass of an interior one (a finite-volume end),
// so its tension force is -T_{n-2} q_{n-2} / (ds/2) and the tip force acts as
// F_tip / (ds/2). Bending: the 5-point D4 with ghost nodes, X_{-1} = X_1 - 2 ds tau0
// (clamped at angle tau0) or 2 X_0 - X_1 (hinged); X_n = 2X_{n-1} - X_{n-2},
// X_{n+1} = 4X_{n-1} - 4X_{n-2} + X_{n-3} (X_ss = X_sss = 0 at the free end).
//
// One step (Predict, then the constraint projection of FilamentSystem):
//  1. bending implicit, the external forces explicit, no constraint force:
//       (I + dt^2 gamma D4) Y = X* + dt^2 f,   X* = 2X^n - X^{n-1},  Y_0 = base(t^{n+1});
//     the matrix is constant: inverted once per dt (dense, from its LU).
//  2. the tension T^{n+1} (and the tip spring's force) as the Lagrange
//     multipliers of the inextensibility constraint at t^{n+1}: Gauss-Newton on
//     |Y_{e+1} - Y_e|^2 = ds^2 for every edge, Y += dt^2 D_T(dT), T += dT, from
//     T = 0, the forces along the edges of the iterate (a fast projection,
//     Goldenthal et al. 2007, ACM Trans. Graph. 26, 49), with backtracking; each
//     iteration one tridiagonal solve (with the tip spring, a bordered system;
//     filament_system.hpp). Forces along the edges of X^n instead (SHAKE) would
//     make T exactly the multiplier of T q^n, but stalled in the retina case
//     where the first edges turn quickly; here T is the multiplier to O(dt^2). The constraint holds
//     to round-off, so no drift correction is needed; the prescribed position of
//     node 0 at t^{n+1} brings the base's acceleration into the tension of the
//     first edge (the discrete form of the paper's Eq. 5). Constraint forces
//     carried over from the previous step into step 1 would act through the
//     bending-filtered response there and the direct one here, which drifts
//     (stiff tip springs blow up); starting from zero keeps them consistent.
//     With FilamentSystem::consistent (the constraint coupling) the fast
//     projection's result is the start of Newton's method on the step's
//     equations with the forces along the final edges, Y = Y_pred + c D_q(Y)(T),
//     so that T is exactly their multiplier and the step a function of its
//     inputs, not of the iteration's path (filament_system.hpp).
//  3. velocity by the second-order backward difference.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "core/petsc_util.hpp"
#include "io/checkpoint.hpp"

namespace rf {

enum class BaseCondition { Clamped, Hinged };

class Filament {
 public:
  // X0: 2n interleaved positions with edges of length 1/(n-1) (checked), at rest.
  // tangent0: the clamping direction (unit), used when base == Clamped.
  PetscErrorCode Init(MPI_Comm comm, const std::string &name, const std::vector<double> &X0, double gamma,
                      BaseCondition base, const Eigen::Vector2d &tangent0);

  // Step 1: the predicted positions Y. f: 2n explicit accelerations; kappa,
  // U_target: an implicit relaxation kappa (U_target - X_t^{n+1}) of the velocity
  // (the slip term of the feedback forcing, and damping; kappa = 0: none;
  // U_target: 2n values, or empty for zero); tip: a point force on the free end.
  // Variable steps use the three-level formula
  //   X^{n+1} = X^n + (dt/dt_old)(X^n - X^{n-1}) + c a,  c = dt (dt + dt_old) / 2,
  // (c = dt^2 for a constant step; c = dt^2/2 and X* = X^0 + dt V^0 on the first),
  // with X_t^{n+1} from the BDF2 formula of Commit(). The relaxation is implicit, so
  // it does not bound dt: (1 + c kappa a) Y + c gamma D4 Y = X* + c (f + kappa (U - v0)).
  // With bending_damping eta > 0 (Kelvin-Voigt) the bending moment also has a
  // part eta X_sst, the acceleration -eta D4 X_t^{n+1}, implicit as well:
  // gamma becomes gamma + eta a in the matrix and c eta D4 v0 joins the right side.
  double bending_damping = 0;  // eta (-flap_bending_damping), in the scaling of gamma times time
  // time_order 2 (the constraint coupling, the structure-only cases): X_tt^{n+1} from the four levels t^{n+1} .. t^{n-2}
  // (the second derivative of their cubic; (2 X^{n+1} - 5 X^n + 4 X^{n-1} - X^{n-2}) / dt^2
  // for a constant step), so X^{n+1} = X* + c a with c = 1 / w_0 (dt^2 / 2) and
  // X* = (5 X^n - 4 X^{n-1} + X^{n-2}) / 2: second order, and damping the modes with
  // omega dt >> 1 (the unresolved folds) while a resolved mode loses about
  // (omega dt)^3 / 2 of its amplitude per radian. The first two steps (and a step
  // after a restart from a checkpoint without X^{n-2}) take the three-level formula.
  // time_order 1 (the paper's scheme): always the three-level formula, first order
  // (damping omega^2 dt / 2).
  int time_order = 1;
  PetscErrorCode Predict(double dt, const Eigen::Vector2d &base_new, const std::vector<double> &f, double kappa,
                         const std::vector<double> &U_target, const Eigen::Vector2d &tip);
  // Step 3: accepts Y as X^{n+1} (velocity by the variable-step BDF2 formula).
  void Commit(double dt);
  // The velocity X_t^{n+1} that Commit(dt) would give the iterate Y.
  std::vector<double> TrialVelocity(double dt) const;

  // For the projection (filament_system.cpp): the tridiagonal rows of the
  // linearised edge constraints at the iterate Y (rhs = -residual), and the
  // update Y += c D_T(dT) (+ tip_disp on the free end).
  void ConstraintRows(std::vector<double> *lo, std::vector<double> *di, std::vector<double> *up,
                      std::vector<double> *rhs);
  void ApplyTension(const std::vector<double> &dT, const Eigen::Vector2d &tip_disp);
  // dY += the displacement ApplyTension() gives the constraint-force increments dT (and tip_disp on the free end).
  void TensionDisplacement(const std::vector<double> &dT, const Eigen::Vector2d &tip_disp,
                           std::vector<double> *dY) const;
  // The linear response of step 1 to a change da of the external accelerations
  // (2n values): dY = c (diag I + c gamma D4)^-1 da at nodes 1 .. n-1, with the
  // matrix of the last Predict(); 0 at the base. For the Jacobian of the
  // constraint coupling (FilamentSystem::LinearResponse).
  void PredictResponse(const std::vector<double> &da, std::vector<double> *dY) const;
  // The same for the columns of da (2n x K) at once, into dY (2n x K; one solve).
  void PredictResponse(const Eigen::MatrixXd &da, Eigen::MatrixXd *dY) const;
  // dX_t^{n+1} / dY of the last Predict() (the BDF2 formula's leading factor).
  double VelocityFactor() const { return a_; }
  // The length of the last committed step (0 before the first).
  double LastStep() const { return dt_old_; }
  // The displacement per unit constraint force in the projection: c / (1 + c kappa a).
  double StepFactor() const { return c_proj_; }
  double ConstraintResidual() const;  // max | |E_e|^2 / ds^2 - 1 | at Y
  Eigen::Vector2d EdgeDirection(PetscInt e) const { return {q_[2 * e], q_[2 * e + 1]}; }  // of the iterate

  PetscInt Points() const { return n_; }
  double Ds() const { return ds_; }
  Eigen::Vector2d Node(const std::vector<double> &a, PetscInt k) const { return {a[2 * k], a[2 * k + 1]}; }
  Eigen::Vector2d Tip() const { return Node(X, n_ - 1); }
  Eigen::Vector2d Tip(const std::vector<double> &a) const { return Node(a, n_ - 1); }
  // max | X_s . X_s - 1 | over the edges of X.
  double LengthError() const;
  // Tension averaged to the nodes (0 at the free end), for output.
  std::vector<double> NodeTension() const;
  // Lagrangian weights (trapezoidal: ds inside, ds/2 at both ends).
  std::vector<double> Weights() const;

  // Checkpoint (the factorisation is rebuilt at the next step).
  void SaveState(StateBag *bag, const std::string &prefix) const;
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag, const std::string &prefix);

  std::string name;
  double gamma = 0;
  BaseCondition base = BaseCondition::Clamped;
  Eigen::Vector2d tangent0{1, 0};
  std::vector<double> X, X_old, Y;  // positions at t^n, t^{n-1}, and the iterate for t^{n+1}
  std::vector<double> X_old2;       // at t^{n-2} (empty until two steps are taken)
  std::vector<double> V;            // velocity at t^n
  std::vector<double> T;            // edge tension (n - 1)
  std::vector<double> F;            // force on the fluid per unit length (feedback), 2n
  std::vector<double> feedback_integral;  // int_0^t (U_ib - X_t) dt', 2n
  std::vector<double> U_ib;               // fluid velocity interpolated at the points (last step), 2n
  PetscInt steps = 0;

 private:
  PetscErrorCode Factor(double c, double diag, double stiffness);
  // Extended node j in [-1, n+1] as sum_m c_m X_{m+1} + const: the coefficients
  // over the unknowns (nodes 1 .. n-1) and the constant's dependence on X_0, tau0.
  struct Ext {
    std::vector<std::pair<PetscInt, double>> c;  // (unknown index m = k - 1, coefficient)
    double cx0 = 0;                              // coefficient of X_0
    double ct = 0;                               // coefficient of ds * tau0
  };
  Ext Extended(PetscInt j) const;
  double MaxEdgeError(const std::vector<double> &P) const;  // max | |E_e|^2 / ds^2 - 1 | of positions P
  double Weight(PetscInt k) const { return k == 0 ? 0.0 : (k == n_ - 1 ? 2.0 : 1.0); }

  PetscInt n_ = 0;
  double a_ = 0;  // VelocityFactor()
  double ds_ = 0, c_factored_ = -1, diag_factored_ = -1, stiffness_factored_ = -1, c_ = 0, c_proj_ = 0, dt_old_ = 0, dt_old2_ = 0;
  std::vector<double> q_;  // edge directions of the iterate (over ds): the directions of the tension forces
  Eigen::SparseMatrix<double> D4_;  // over the unknowns, times ds^4
  Eigen::MatrixXd D4const_;         // (n-1) x 2: coefficient rows of X_0 and ds tau0 (times ds^4)
  Eigen::MatrixXd inv_;             // the bending matrix's inverse (Factor)
};

}  // namespace rf
