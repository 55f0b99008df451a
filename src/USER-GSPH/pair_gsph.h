/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(gsph,PairGSPH);
// clang-format on
#else

#ifndef LMP_PAIR_GSPH_H
#define LMP_PAIR_GSPH_H

#include "pair.h"

#include <vector>

namespace LAMMPS_NS {

// Internal forces of Galerkin SPH (paper eq. 36): f_J -= w_I P_I B_IJ summed over particles I
// and their reference partners J, with F_I from the same B_IJ. The shape data come from
// fix gsph/reference, the stresses from the fix gsph/material of each particle's group.
class PairGSPH : public Pair {
 public:
  PairGSPH(class LAMMPS *);
  ~PairGSPH() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void *extract(const char *, int &) override;
  void init_list(int, class NeighList *) override;
  double memory_usage() override;

  double stable_dt() const { return dt_stable; }    // min over local particles of size / c
  // a fix that sets the step from stable_dt() asks for it in its init(), after this init_style;
  // once: for the next force evaluation only (the check of a fixed step at setup)
  void request_stable_dt(bool once = false) { (once ? want_dt_once : want_dt) = true; }
  // the forces alone (into atom->f, ghosts included): no particle state is written
  void compute_forces_only();

 protected:
  double cutfactor, stab, visc_q1, visc_q2, cut_global, rmax;
  bool visc, wcell;
  class FixGSPHReference *ref;
  std::vector<class FixGSPHMaterial *> materials;
  double dt_stable, eng_stab;
  bool stab_smallest;              // stabilize/length smallest (else volume)
  bool want_dt = false;            // compute dt_stable (a root per particle-step otherwise spared)
  bool want_dt_once = false;       // compute it in the next evaluation only
  bool commit = true;              // write stresses, F, history (false: compute_forces_only)
  std::vector<double> hist_dry;    // a particle's history while !commit
  double contact = 0.0;            // contact between bodies: penalty factor (0 = off)
  double cut_contact = 0.0;        // its list's cutoff, the largest contact distance
  class NeighList *clist = nullptr;
  std::vector<class FixGSPHIntegrate *> integrators;    // their half kicks, for the setup
  std::vector<double> vsetup;                           // velocities the setup's forces see

  void allocate();
  void prefetch_rows(int, int, bool) const;
  void contact_forces();
  void virial_atom(int i, int dim, double wJ, const double *S, double kk, const double *dn,
                   const double *d);
  const double *force_velocities();
  static bool same_F(const double *, const double *);
  class FixGSPHMaterial *material_of(int) const;
};

}    // namespace LAMMPS_NS

#endif
#endif
