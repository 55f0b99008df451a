/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(gsph/material,FixGSPHMaterial);
// clang-format on
#else

#ifndef LMP_FIX_GSPH_MATERIAL_H
#define LMP_FIX_GSPH_MATERIAL_H

#include "fix_gsph_rows.h"

#include <memory>

namespace GSPH {
class Material;
}

namespace LAMMPS_NS {

// Binds the particles of a group to one constitutive model and keeps the model's history
// variables (the rows, allocated only if the model has any) with the atoms.
class FixGSPHMaterial : public FixGSPHRows {
 public:
  FixGSPHMaterial(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;

  void set_arrays(int) override;

  double *history(int i) { return ncols ? rows[i] : nullptr; }
  int nhistory() const { return nhist; }
  // the energy density of the last step (after the history in the row; NaN: not known, e.g.
  // from a restart file of an earlier version), which a run's setup reports unchanged
  double *last_energy(int i) { return ncols ? rows[i] + nhist : nullptr; }

  std::unique_ptr<GSPH::Material> model;
  double rho0;       // reference mass density
  double c0;         // elastic wave speed at rho0, for the stable time step
  double modulus;    // K + 4/3 G: stiffness scale of the pair stabilization
  double temp0;      // initial temperature of models with heating/softening
  bool heat;         // model reads/writes the temperature

 private:
  int nhist = 0;                   // the model's history doubles (the rows hold one more)
  bool history_checked = false;    // the first setup looked for atoms stressed before this fix
  void take_history();
};

}    // namespace LAMMPS_NS

#endif
#endif
