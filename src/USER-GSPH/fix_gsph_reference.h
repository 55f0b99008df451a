/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(gsph/reference,FixGSPHReference);
// clang-format on
#else

#ifndef LMP_FIX_GSPH_REFERENCE_H
#define LMP_FIX_GSPH_REFERENCE_H

#include "fix.h"

#include <memory>
#include <vector>

namespace GSPH {
struct SmoothingWork;
}

namespace LAMMPS_NS {

// Owns the reference configuration of Galerkin SPH: for every particle I its partners J and
// the smoothed gradients B_IJ = grad N_J(X_I) (SCNI or nodal), the deformation accumulated up
// to the last reset and the quadrature weight. The data travel with their atom (exchange,
// restart); tags are resolved to local indices after every reneighboring.
class FixGSPHReference : public Fix {
  friend class PairGSPH;

 public:
  enum { UPDATED, TOTAL, EULERIAN };
  enum { SCNI, NODAL };

  FixGSPHReference(class LAMMPS *, int, char **);
  ~FixGSPHReference() override;
  int setmask() override;
  void init() override;
  void init_list(int, class NeighList *) override;
  void setup_post_neighbor() override;
  void setup_pre_force(int) override;
  void post_neighbor() override;
  void pre_force(int) override;

  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  double compute_vector(int) override;

  int kernel() const { return kernel_style; }
  double max_initial_radius() const;

 protected:
  int kernel_style, integration, every;
  double adaptive;      // reset when max |F_rel - I| exceeds this (0 = off)
  double listfactor;    // candidate search radius = listfactor * max support radius
  double rcond_min;
  class NeighList *list;

  int maxpartner, nmax_local;
  int *npartner;
  tagint **partner;
  double **bgrad;    // 3*maxpartner per atom
  double **facc;     // deformation gradient of the reference configuration (9)
  double *wvol;      // quadrature weight of the particle in the reference configuration
  int **pindex;      // local index of each partner, valid until the next reneighboring

  int built;
  bigint last_reset;
  double maxdev;    // max |F_rel - I| of the last force evaluation, set by the pair
  bigint nresets;
  double reset_time;
  double cutlist, rcap;
  double support_cap = 0.0;    // grown supports <= cap x initial radius (0: half the search)
  double *r0;                  // initial support radius of the atom
  int grow_support;
  int store_shape;    // keep N_J(X_I) per partner (for pair stabilization)
  double **nshape;
  double **dacc;              // non-affine deviation carried over resets (stabilization)
  double prune_tol;           // drop partners with |B_IJ| below this fraction of the largest
  double cell_ratio = 1.0;    // sum of cell volumes / sum of particle volumes at the last build
  bigint nfallback_local,
      nfallback;    // particles that fell back to the nodal gradient
  GSPH::SmoothingWork *work;
  std::vector<double> buf_B, buf_pb, buf_pn, buf_ext, buf_G;
  std::vector<int> buf_pj, buf_ovrow;
  std::unique_ptr<int[]> comp_j;    // list entries within search + skin, per atom
  std::vector<int> comp_off;
  size_t comp_cap = 0;
  bigint comp_stamp = -1;    // neighbor->ncalls when they were taken
  int comp_nall = -1;

  void reset_reference();
  void build();
  void resolve();
  void grow_partners(int);
};

}    // namespace LAMMPS_NS

#endif
#endif
