#include "coupling/coupling.hpp"

#include "core/petsc_util.hpp"
#include "core/log_events.hpp"
#include "coupling/constraint.hpp"
#include "coupling/paper_scheme.hpp"

namespace rf {

PetscErrorCode StepFlaps(MPI_Comm comm, const FlapDrive &drive, const std::vector<Eigen::Vector2d> &bases0,
                         double shift, double h, const std::vector<double> &a, double rate,
                         const std::vector<double> &target, FilamentSystem *flaps) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().flap_solve, 0, 0, 0, 0));
  // Filament::Predict relaxes towards one velocity at one rate: the scheme's
  // (rate towards target) and the damping's (towards rest) combined.
  const double kappa = rate + drive.damping;
  std::vector<Eigen::Vector2d> bases;
  std::vector<std::vector<double>> accel, relax;
  PetscInt offset = 0;
  for (size_t i = 0; i < flaps->flaps.size(); ++i) {
    const PetscInt n = flaps->flaps[i].Points();
    std::vector<double> ai(2 * n, 0.0), ui(2 * n, 0.0);
    for (PetscInt k = 0; k < 2 * n; ++k) {
      if (!a.empty()) ai[k] = a[2 * offset + k];
      if (!target.empty()) ui[k] = kappa > 0 ? rate * target[2 * offset + k] / kappa : 0.0;
    }
    for (PetscInt k = 0; k < n; ++k) {
      ai[2 * k] += drive.gravity[0];
      ai[2 * k + 1] += drive.gravity[1];
    }
    accel.push_back(ai);
    relax.push_back(ui);
    bases.push_back(bases0[i] + Eigen::Vector2d(shift, 0));
    offset += n;
  }
  PetscCall(flaps->Step(comm, h, bases, accel, kappa, relax));
  PetscCall(PetscLogEventEnd(Events().flap_solve, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<PointGroup> FlapGroups(const FilamentSystem &flaps) {
  std::vector<PointGroup> groups;
  PetscInt offset = 0;
  for (const Filament &f : flaps.flaps) {
    groups.push_back({"flap " + f.name, offset, f.Points()});
    offset += f.Points();
  }
  return groups;
}

void FlapPositions(const FilamentSystem &flaps, std::vector<double> *xy) {
  xy->clear();
  for (const Filament &f : flaps.flaps) xy->insert(xy->end(), f.X.begin(), f.X.end());
}

PetscErrorCode CreateCoupling(MPI_Comm comm, const WallOptions *wall, std::unique_ptr<Coupling> *coupling) {
  PetscFunctionBeginUser;
  if (wall && wall->treatment == WallTreatment::Boundary) *coupling = std::make_unique<ConstraintCoupling>();
  else *coupling = std::make_unique<PaperCoupling>();
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
