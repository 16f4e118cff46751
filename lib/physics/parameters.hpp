// Physical parameters of the retina problem in physical units (Table 1 of
// Kheirandish et al. 2022) and the dimensionless numbers derived from them
// (../docs/MODEL.md section 2):
//   wall motion        X_p = A sin(omega t), A = alpha R / 2, D = 2 d, omega = 2 pi / D,
//                      U = omega A, d = d0 + d1 alpha (main sequence, Becker 1989)
//   scales             lengths L, velocities U, time L / U, pressure rho_f U^2
//   Reynolds number    Re = rho_f U L / mu
//   period             T = D U / L = 2 pi A / L
//   flap               K_b = E a^3 / 12, rho_1 = (rho_s - rho_f) a,
//                      eps = rho_1 / (rho_f L), gamma = K_b / (rho_1 U^2 L^2)
// -reynolds and -flap_gamma override the derived Re and gamma.
#pragma once

#include "core/petsc_util.hpp"
#include "io/json.hpp"

namespace rf {

struct PhysicalParameters {
  // Inputs (SI units).
  PetscReal flap_density = 1300.0;       // rho_s, kg/m^3
  PetscReal flap_length = 2.0e-3;        // L, m
  PetscReal flap_thickness = 120e-6;     // a, m
  PetscReal flap_youngs_modulus = 240.0; // E, Pa
  PetscReal fluid_density = 1000.0;      // rho_f, kg/m^3
  PetscReal fluid_viscosity = 1.065e-3;  // mu, Pa s
  PetscReal eye_radius = 12e-3;          // R, m
  PetscReal alpha_deg = 8.0;             // saccade amplitude, degrees
  PetscReal saccade_duration = 0;        // d, s (0: from the main-sequence law)
  PetscReal law_intercept = 0.021;       // d0, s
  PetscReal law_slope = 0.0022;          // d1, s per degree
  PetscReal reynolds_override = 0;       // -reynolds (0: derived)
  PetscReal gamma_override = 0;          // -flap_gamma (0: derived)

  // Derived.
  PetscReal duration = 0;      // d, s
  PetscReal period_dim = 0;    // D = 2 d, s
  PetscReal omega_dim = 0;     // 2 pi / D, 1/s
  PetscReal amplitude_dim = 0; // A, m
  PetscReal velocity = 0;      // U, m/s
  PetscReal bending_stiffness = 0;  // K_b, N m
  PetscReal rho1 = 0;          // rho_1, kg/m^2
  PetscReal reynolds = 0;      // Re (after the override)
  PetscReal reynolds_derived = 0;
  PetscReal period = 0;        // T (dimensionless)
  PetscReal amplitude = 0;     // A / L
  PetscReal eps = 0;           // rho_1 / (rho_f L)
  PetscReal gamma = 0;         // after the override
  PetscReal gamma_derived = 0;

  // Reads the inputs (options below) and derives. read_gamma: whether the case
  // uses -flap_gamma (cases without flaps do not read it).
  PetscErrorCode SetFromOptions(MPI_Comm comm, bool read_gamma);
  // Derives the dimensionless numbers from the inputs; checks them.
  PetscErrorCode Derive(MPI_Comm comm);
  JsonObject ToJson() const;
  // Dimensionless wall displacement, velocity and acceleration at time t.
  PetscReal WallDisplacement(PetscReal t) const;
  PetscReal WallVelocity(PetscReal t) const;
  PetscReal WallAcceleration(PetscReal t) const;
};

}  // namespace rf
