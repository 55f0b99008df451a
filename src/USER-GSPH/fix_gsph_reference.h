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

#include "gsph_smoothing.h"

#include <memory>
#include <vector>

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
  void min_post_neighbor() override;
  void min_pre_force(int) override {}    // the reference stays fixed within a minimization
  void pre_force(int) override;
  void setup_pre_reverse(int, int) override;
  void pre_reverse(int, int) override;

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
  // linear shape values N[k] of local atom i's partners pindex_of(i)[k] at the reference point
  // x0_i + d: the field there is sum_k N[k] x_j; false where the fit is singular. Support
  // metric needs the ghosts' F_acc current (forward comm) first.
  bool field_shape(int i, const double d[3], std::vector<double> &N);
  // the field there, x_i + sum_k N[k] (x_j - x_i)
  void field_value(int i, const std::vector<double> &N, double xh[3]) const;
  int partners_of(int i) const { return npartner[i]; }
  const int *pindex_of(int i) const { return pindex[i]; }
  const double *facc_of(int i) const { return facc[i]; }
  bool metric_supports() const { return grow_support == 2; }

 protected:
  int kernel_style, integration, every;
  double adaptive;      // reset when max |F_rel - I| exceeds this (0 = off)
  double listfactor;    // candidate search radius = listfactor * max support radius
  double rcond_min;
  class NeighList *list;

  int maxpartner, nmax_local;
  int maxpartner_seen = 0;    // most partners of an atom in any build (f_ID[3])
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
  tagint *ownid = nullptr;     // the atom's ID when its rows were built (IDs renumbered?)
  int grow_support;
  int store_shape;         // keep N_J(X_I) per partner (for pair stabilization)
  int shape_quadratic;     // shape values with the complete quadratic basis (else linear)
  double shape_support;    // ... over the support radii scaled by this
  double **nshape;
  double **dacc;    // non-affine deviation carried over resets (stabilization)
  std::vector<class FixGSPHWall *> walls;       // walls whose plane bounds the cells (hold centre)
  std::vector<class FixGSPHWall *> allwalls;    // every gsph/wall (remap skips what they hold)
  int remap = 0;    // reset: move free particles to the field's value at their material point
  std::vector<double> fs_rel, fs_vol, fs_rad, fs_G;    // field_shape scratch
  int cell_pullback = 0;          // build the cells among the candidates pulled back by F_acc^-1
  std::vector<double> buf_xr;     // remapped positions of the local atoms
  int blend = 0;                  // steps over which a reset's force jump fades out (0: off)
  bigint blend_start = -1;        // step of the last blended reset (-1: none)
  double **fjump = nullptr;       // force of the old reference minus the new one's there
  std::vector<double> buf_f;      // atom->f kept while blend evaluates the pair forces
  double prune_tol;               // drop partners with |B_IJ| below this fraction of the largest
  double spacing_factor = 1.0;    // surface-cell test: loose bound >= this x local spacing
  double cell_ratio = 1.0;        // sum of cell volumes / sum of particle volumes at the last build
  bigint nlinear_local = 0, nlinear = 0;    // shape quadratic: linear fallbacks (last build)
  bigint nfallback_local,
      nfallback;    // particles that fell back to the nodal gradient
  GSPH::SmoothingWork *work;
  std::vector<double> buf_B, buf_pb, buf_pn, buf_ext, buf_G;
  std::vector<int> buf_pj, buf_ovrow;
  // candidates of the atom being built: relative positions, volumes, radii, metrics,
  // local indices, shape values, kept flags; and its smoothing cell
  std::vector<double> buf_cx, buf_cvol, buf_cR, buf_cG, buf_N, buf_Rq;
  std::vector<int> buf_cidx;
  std::vector<char> buf_keep;
  GSPH::VoronoiCell buf_cell;
  // settings of the build in progress (build, candidate_list)
  struct BuildPass {
    int dim = 3;
    bool metric = false;      // support metric: buf_G holds G per local + ghost atom
    bool use_comp = false;    // candidates from the compact list, not the neighbor list
    bool record = false;      // this build records the compact list
    bool bodies = false;      // the group holds several bodies (molecule IDs): partners within one
    double cut2 = 0.0;        // squared search radius
    double rc2 = 0.0;         // squared compact-list radius (search + skin)
    int mp_old = 0;           // maxpartner when the build started (row width)
    int maxlocal = 0;         // most partners of a local atom
    int maxkept = 0;          // most kept candidates of a local atom (bound of its partners)
  } pass;
  std::unique_ptr<int[]> comp_j;    // list entries within search + skin, per atom
  std::vector<int> comp_off;
  size_t comp_cap = 0;
  bigint comp_stamp = -1;    // neighbor->ncalls when they were taken
  int comp_nall = -1;

  void reset_reference();
  void remap_positions();
  void blended_reset();
  double blend_weight() const;
  void add_pair_forces(double);
  void adopt_deformation();
  int peratom_fixed() const;         // exchanged doubles per atom besides its partner rows
  int pack_rows(int, double *);      // the per-atom data of exchange and restart ...
  int unpack_rows(int, double *);    // ... but the own ID (exchange only)
  void build();
  void check_atoms();
  void check_minimize();
  void support_extents(int);
  void candidate_list(int);
  void build_atom(int);
  int gather_candidates(int, bool);
  GSPH::MLSNodes candidate_nodes(int);
  int scni_atom(int, int &, GSPH::MLSNodes &, double &);
  double scni_cell(int, int, double);
  int faces_reach_filter(int, int, double, double);
  int nodal_fallback(int, int &, GSPH::MLSNodes &);
  void check_mls_status(int, int, int);
  void shape_values(int, const GSPH::MLSNodes &, int);
  void store_partners(int, int);
  void update_cell_ratio();
  void log_fallbacks();
  void flush_overflow();
  void set_reference_positions();
  void resolve();
  void grow_partners(int);
};

}    // namespace LAMMPS_NS

#endif
#endif
