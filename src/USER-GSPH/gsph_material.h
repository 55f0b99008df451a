/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids (LAMMPS package USER-GSPH)

   Constitutive models as a pure numerical unit (no LAMMPS headers).

   Conventions shared by all models:
   - deformation gradients are row-major 3x3 (F[3*i+j] = F_ij);
   - symmetric tensors are 6 comps in the order xx yy zz xy xz yz;
   - stresses returned are Cauchy stresses; energies and plastic work are per unit
     reference (undeformed) volume, i.e. Kirchhoff-based.

   Elastic-plastic models (j2, johnson_cook) are multiplicative, F = Fe Fp (Simo 1992,
   de Souza Neto et al. 2008 Box 14.3): the history is the elastic left Cauchy-Green tensor,
   stored as be - I (6 comps; the deviation from identity keeps full precision at small
   strain). The update needs only the increment f = F_new F_old^-1 and the history, so the
   caller may reset its reference configuration at will as long as F_new and F_old of one
   call are measured from the same reference. The volume ratio is taken from be
   (J = sqrt(det be), plastic flow is isochoric), not from F_new.
   The elastic models (linear, neohookean) use the total F_new by default (no history);
   with the keyword "incremental 1" they carry b - I as history and use f like the
   plastic models, which makes them independent of reference resets too.
------------------------------------------------------------------------- */

#ifndef GSPH_MATERIAL_H
#define GSPH_MATERIAL_H

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace GSPH {

// per-particle state the models read/write (the batch entry point takes arrays of these fields)
struct MaterialPoint {
  double eps_p;          // equivalent plastic strain (in/out)
  double eps_p_rate;     // equivalent plastic strain rate of the last step (out)
  double temperature;    // temperature (in/out when the model needs it)
};

class Material {
 public:
  virtual ~Material() = default;
  virtual const char *name() const = 0;

  // doubles of history per particle (0 for purely elastic models without "incremental")
  virtual int nhistory() const = 0;
  // history at F = I (be - I = 0 for the models here)
  virtual void init_history(double *h) const;
  // The history that gives Cauchy stress sigma (xx yy zz xy xz yz) at the total deformation
  // gradient F, for a fix defined again over atoms an earlier one deformed; false where the
  // model cannot tell it from the stress (h is then left as it is).
  virtual bool history_from_stress(const double F[9], const double sigma[6], double *h) const;
  // true when temperature[] is read or written (johnson_cook with softening or heating)
  virtual bool needs_temperature() const { return false; }
  // true when eps_p[] / eps_p_rate[] are read or written
  virtual bool is_plastic() const { return false; }

  // Batch update of n particles. Particle k: F_new[k], F_old[k] (total deformation gradients
  // at the end and start of the step, same reference), history h + k*nhistory(),
  // eps_p[k], eps_p_rate[k], temperature[k]. Writes sigma[k] (Cauchy), psi[k] (stored
  // elastic energy per reference volume), dwp[k] (plastic work increment per reference
  // volume). psi, dwp may be nullptr; temperature may be nullptr if !needs_temperature();
  // eps_p, eps_p_rate may be nullptr if !is_plastic(); F_old and h are not read by elastic
  // models without history. A particle with det F <= 0 or a non-finite F gets zero stress
  // and keeps its state; the index of the first such particle is returned, -1 if none.
  virtual int update(int n, const double (*F_new)[9], const double (*F_old)[9], double dt,
                     double *h, double *eps_p, double *eps_p_rate, double *temperature,
                     double (*sigma)[6], double *psi, double *dwp) const = 0;

  // one particle through the batch entry point (tests, diagnostics; not for the hot path)
  int update_point(const double F_new[9], const double F_old[9], double dt, double *h,
                   MaterialPoint &mp, double sigma[6], double *psi = nullptr,
                   double *dwp = nullptr) const;

  // sqrt((K + 4/3 G) / rho0): longitudinal wave speed for the stable time step
  virtual double wave_speed(double rho0) const;
  virtual double bulk_modulus() const = 0;
  virtual double shear_modulus() const = 0;
};

// Factory from keyword/value pairs (the LAMMPS fix forwards its arguments).
// Models and keywords:
//   linear        St. Venant-Kirchhoff         E nu [incremental 0|1]
//   neohookean    compressible neo-Hookean     E nu [incremental 0|1]
//   j2            Hencky + von Mises, linear isotropic hardening sigma_y = sigma0 + H eps_p:
//                 E nu sigma0 and exactly one of
//                   H   plastic hardening modulus (slope of sigma_y vs eps_p)
//                   Et  tangent modulus of the bilinear uniaxial law (slope of stress vs
//                       total strain after yield), converted to H = E Et / (E - Et)
//   johnson_cook  Hencky + von Mises, sigma_y = (A + B eps_p^n) * rate term * (1 - T*^m):
//                 E nu A B n; rate 0|1|2 (off | (1 + r)^C | 1 + C ln max(r,1); default 1)
//                 with C [eps0 = 1]; soften 0|1 (default 1) with Tr Tm m;
//                 heat 0|1 (default 1) with rho Cp [chi = 0.9]
//                 (rho is the reference density; heating is chi sigma_y d eps_p / (rho Cp),
//                 sigma_y the Kirchhoff flow stress, i.e. plastic work per unit mass).
// Returns nullptr and fills err (naming the keyword) on an unknown model or keyword, a
// repeated or missing keyword, or an invalid value.
std::unique_ptr<Material> create_material(const std::string &model,
                                          const std::vector<std::pair<std::string, double>> &params,
                                          std::string &err);

}    // namespace GSPH

#endif
