/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#ifdef ATOM_CLASS
// clang-format off
AtomStyle(gsph,AtomVecGSPH);
// clang-format on
#else

#ifndef LMP_ATOM_VEC_GSPH_H
#define LMP_ATOM_VEC_GSPH_H

#include "atom_vec.h"

namespace LAMMPS_NS {

// Per-particle state of Galerkin SPH, stored in fields that Atom already registers so that
// dump, restart, migration and Python's extract_atom work unchanged:
//   rmass mass, vfrac reference volume (quadrature weight, updated at reference resets),
//   radius kernel support radius R = 2h, x0 reference position, rho current density,
//   smd_data_9 total deformation gradient F (row-major), smd_stress Cauchy stress
//   (xx yy zz xy xz yz), eff_plastic_strain(_rate), temperature, damage, molecule = body id.
class AtomVecGSPH : public AtomVec {
 public:
  AtomVecGSPH(class LAMMPS *);

  void grow_pointers() override;
  void create_atom_post(int) override;
  void data_atom_post(int) override;
  int property_atom(const std::string &) override;
  void pack_property_atom(int, double *, int, int) override;

 private:
  double *rmass, *vfrac, *radius, *rho, *eps_p, *eps_p_rate, *temperature, *damage;
  double **x0, **defgrad, **stress;
  tagint *molecule;

  void reset_state(int);
};

}    // namespace LAMMPS_NS

#endif
#endif
