// One or two filaments advanced together, with the tip spring of the retina
// case (MODEL.md section 3): the tips of two flaps joined by a spring of rest
// length Delta that acts only when stretched,
//     F_tip,left = -k (|d| - Delta)_+ d / |d|,  F_tip,right = -F_tip,left,  d = X_left(1) - X_right(1).
// The spring enters the constraint projection of the step (structure/filament.hpp)
// in compliance form: its force lambda >= 0 is an unknown with
//     |d| - Delta - lambda / k = 0   while the spring is stretched (lambda = 0 otherwise),
// solved with both flaps' edge constraints as one bordered tridiagonal system
// (Schur complement on lambda). It is therefore unconditionally stable for any
// stiffness k (k = 0 means an inextensible string between the tips); the tip
// distance exceeds Delta by lambda / k at most.
#pragma once

#include <functional>
#include <vector>

#include "structure/block_tridiagonal.hpp"
#include "structure/filament.hpp"

namespace rf {

struct TipSpring {
  bool enabled = false;
  double rest = 1.0 / 3;    // Delta
  double stiffness = 1e6;   // k_sigma (0: inextensible string)
  double lambda = 0;        // current force (>= 0)
  bool active = false;
  double max_excess = 0;    // max over the run of |d| / Delta - 1
  double last_excess = 0;
};

class FilamentSystem {
 public:
  std::vector<Filament> flaps;
  TipSpring spring;
  PetscInt last_iterations = 0;  // projection iterations of the last step
  PetscInt max_iterations = 50;
  double tolerance = 1e-12;      // on | |E_e|^2 / ds^2 - 1 | and on the spring's equation
  // The step as a function of its inputs (the constraint coupling): after the
  // fast projection, Newton's method on the step's equations with the
  // constraint forces along the final edges,
  //     Y = Y_pred + c D_q(Y)(T) (+ the spring's force along the final tips' line),
  //     |E_e(Y)| = ds,  |d| - Delta - lambda / k = 0 (stretched),
  // whose solution does not depend on the iteration's path (the fast
  // projection's does, to O(c T dq): at a taut tip spring that made the step
  // a discontinuous function of the forces, and the coupling's Newton method
  // stalled). LinearResponse is then the exact derivative (the same matrix).
  bool consistent = false;

  // Advances every flap by dt: bases[i] is flap i's base position at t^{n+1},
  // f[i] its 2n explicit accelerations, kappa and U_target[i] the implicit
  // relaxation of its velocity (Filament::Predict). With commit false the
  // step stops at the iterate Y (state at t^n unchanged, Filament::TrialVelocity
  // gives its velocity), so that it can be taken again with other inputs;
  // Commit() then accepts the last one. With diverged given, a projection that
  // does not converge sets it (the iterate is then of no use) instead of
  // ending the run with an error.
  PetscErrorCode Step(MPI_Comm comm, double dt, const std::vector<Eigen::Vector2d> &bases,
                      const std::vector<std::vector<double>> &f, double kappa,
                      const std::vector<std::vector<double>> &U_target, bool commit = true,
                      bool *diverged = nullptr);
  void Commit(double dt);
  // The derivative of the last Step() (consistent only): the change dV of
  // every flap's velocity X_t^{n+1} (2n values each) for a change da of its
  // external accelerations, through the bending-implicit prediction and the
  // consistent step's equations (the spring's state, stretched or slack,
  // held), with the matrix Polish factored at the step's solution: exact to
  // round-off (tests/unit/test_filament). The flaps' implicit response in the
  // constraint coupling's Schur complement (coupling/constraint.hpp; Goza &
  // Colonius 2017). Call before the next Step().
  PetscErrorCode LinearResponse(const std::vector<std::vector<double>> &da, std::vector<std::vector<double>> *dV);
  // The same for K changes at once: the columns of da (every flap's 2n
  // values, flap after flap: 2 sum n rows), into the columns of dV; one
  // solve with K right sides (the constraint coupling's preconditioner asks
  // for 32 to 120 at a time; the one above is this with K = 1).
  PetscErrorCode LinearResponse(const Eigen::MatrixXd &da, Eigen::MatrixXd *dV);
  void SaveState(StateBag *bag) const;
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag);
  // Tip distance |d| (two flaps).
  double TipDistance() const;
  Eigen::Vector2d TipForce(int flap) const;  // the spring's force on flap's tip

 private:
  PetscErrorCode Project(double *residual, PetscInt *total, const std::function<Eigen::Vector2d()> &tip_vector,
                         const std::function<double()> &residual_of, double compliance, bool coupled);
  // Where the consistent step's unknowns sit: the flaps as one chain of
  // 4-unknown blocks (flap 0 from its base to its tip, flap 1 from its tip
  // to its base, and so on), node k's block holding Y_k (2) and T_{k-1};
  // the fourth place of flap 0's tip block holds the spring's force, the
  // other blocks' fourth place is unused. The Jacobian is then
  // block-tridiagonal (BlockTridiagonal), the spring coupling the two tips'
  // neighbouring blocks.
  struct StepIndex {
    std::vector<PetscInt> first, ne;  // each flap's first block and edge count
    int blocks = 0;
    explicit StepIndex(const std::vector<Filament> &flaps);
    int Block(size_t i, PetscInt k) const {  // node k = 1 .. ne of flap i
      return (int)(i % 2 == 0 ? first[i] + k - 1 : first[i] + ne[i] - k);
    }
    int Y(size_t i, PetscInt k, int d) const { return 4 * Block(i, k) + d; }
    int T(size_t i, PetscInt e) const { return 4 * Block(i, e + 1) + 2; }
    int Lambda() const { return 4 * Block(0, ne[0]) + 3; }
    int Size() const { return 4 * blocks; }
  };
  // Newton's method on the consistent step's equations from the fast
  // projection's result (the spring's state held); ok false where it does
  // not converge. Leaves the factored Jacobian at the solution (kkt_).
  PetscErrorCode Polish(bool with_spring, const std::vector<std::vector<double>> &Ypred, bool *ok);
  // The residual of those equations and their Jacobian at the current state
  // (Ypred: the step's predictions).
  void Equations(bool with_spring, const std::vector<std::vector<double>> &Ypred, Eigen::VectorXd *r,
                 BlockTridiagonal *J) const;
  BlockTridiagonal kkt_, kkt_trial_;  // the Jacobian, and the line search's trial (kept: no allocation per step)
  bool kkt_valid_ = false;
  void SolveLinearised(const std::vector<std::vector<double>> &lo, const std::vector<std::vector<double>> &di,
                       const std::vector<std::vector<double>> &up, const std::vector<std::vector<double>> &rhs,
                       bool with_spring, double g, double compliance, std::vector<std::vector<double>> *dT,
                       double *dlambda, std::vector<Eigen::Vector2d> *tip_disp) const;
  static void Thomas(const std::vector<double> &lo, const std::vector<double> &di, const std::vector<double> &up,
                     std::vector<double> rhs, std::vector<double> *x);
};

}  // namespace rf
