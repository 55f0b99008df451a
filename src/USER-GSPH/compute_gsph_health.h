/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS
// clang-format off
ComputeStyle(gsph/health,ComputeGSPHHealth);
// clang-format on
#else

#ifndef LMP_COMPUTE_GSPH_HEALTH_H
#define LMP_COMPUTE_GSPH_HEALTH_H

#include "compute.h"

namespace LAMMPS_NS {

// Indicators that a particle discretisation has turned unphysical, usable with any atom style
// that stores F in smd_data_9 (gsph, smd): vector = (min nearest-neighbour distance / spacing,
// min det F, max det F, number of atoms with non-finite position or velocity, min clumping
// ratio); per-atom vector = each atom's clumping ratio, so that dumps show where it trips.
class ComputeGSPHHealth : public Compute {
 public:
  ComputeGSPHHealth(class LAMMPS *, int, char **);
  ~ComputeGSPHHealth() override;
  void init() override;
  void init_list(int, class NeighList *) override;
  void compute_vector() override;
  void compute_peratom() override;
  double memory_usage() override;

 private:
  double spacing;
  class NeighList *list;
  double *ratio;    // per-atom clumping ratio of the last scan
  int nmax;
  double nnmin_local;
  bigint scanned;    // timestep of the last scan (-1: none in this run)
  void scan();
};

}    // namespace LAMMPS_NS

#endif
#endif
