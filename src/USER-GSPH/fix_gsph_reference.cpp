/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#include "fix_gsph_reference.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_gsph_material.h"
#include "fix_gsph_wall.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "pair.h"
#include "pair_gsph.h"
#include "update.h"

#include "gsph_args.h"
#include "gsph_build.h"
#include "gsph_material.h"
#include "gsph_mls.h"
#include "gsph_partners.h"
#include "gsph_smoothing.h"
#include "gsph_tensor.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr int NF = 9;

static constexpr double ORIGIN[3] = {0.0, 0.0, 0.0};

/* ---------------------------------------------------------------------- */

FixGSPHReference::FixGSPHReference(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), kernel_style(UPDATED), integration(SCNI), every(100), adaptive(0.0),
    listfactor(1.5), rcond_min(1.0e-12), list(nullptr), maxpartner(0), nmax_local(0),
    npartner(nullptr), partner(nullptr), bgrad(nullptr), facc(nullptr), wvol(nullptr),
    pindex(nullptr), built(0), last_reset(0), maxdev(0.0), nresets(0), reset_time(0.0),
    cutlist(0.0), rcap(0.0), r0(nullptr), grow_support(1), store_shape(0), shape_quadratic(0),
    shape_support(1.5), nshape(nullptr), dacc(nullptr), prune_tol(0.0), nfallback_local(0),
    nfallback(0), work(nullptr)
{
  if (!atom->x0_flag || !atom->vfrac_flag || !atom->radius_flag || !atom->smd_data_9_flag)
    error->all(FLERR, "Fix gsph/reference requires atom_style gsph");
  // partners are kept by ID and looked up after every reneighbouring: without a map each
  // lookup would fail as if the partner had left the ghost region
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR,
               "Fix gsph/reference requires an atom map, see atom_modify (atom_modify map array "
               "before the box is defined)");
  // the rows hold partner IDs: delete_atoms must not compress the IDs, nor reset_atoms id
  // renumber them (both would point the rows at other atoms)
  stores_ids = 1;

  int iarg = 3;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "fix gsph/reference " + kw, error);
    const char *val = arg[iarg + 1];
    if (kw == "kernel") {
      kernel_style = GSPH::choice(error, "Fix gsph/reference", iarg + 1, kw, val,
                                  {"updated", "total", "eulerian"});
    } else if (kw == "integration") {
      integration = GSPH::choice(error, "Fix gsph/reference", iarg + 1, kw, val, {"scni", "nodal"});
    } else if (kw == "every") {
      every = utils::inumeric(FLERR, val, false, lmp);
      if (every < 0) error->all(FLERR, iarg + 1, "Fix gsph/reference: every must be >= 0");
    } else if (kw == "adaptive") {
      adaptive = utils::numeric(FLERR, val, false, lmp);
      if (adaptive < 0.0) error->all(FLERR, iarg + 1, "Fix gsph/reference: adaptive must be >= 0");
    } else if (kw == "search") {
      listfactor = utils::numeric(FLERR, val, false, lmp);
      if (listfactor <= 1.0) error->all(FLERR, iarg + 1, "Fix gsph/reference: search must be > 1");
    } else if (kw == "support") {
      grow_support =
          GSPH::choice(error, "Fix gsph/reference", iarg + 1, kw, val, {"fixed", "grow", "metric"});
    } else if (kw == "cap") {
      support_cap = utils::numeric(FLERR, val, false, lmp);
      if (support_cap < 1.0) error->all(FLERR, iarg + 1, "Fix gsph/reference: cap must be >= 1");
    } else if (kw == "prune") {
      prune_tol = utils::numeric(FLERR, val, false, lmp);
      if (prune_tol < 0.0 || prune_tol >= 1.0)
        error->all(FLERR, iarg + 1, "Fix gsph/reference: prune must be in [0,1)");
    } else if (kw == "spacing") {
      spacing_factor = utils::numeric(FLERR, val, false, lmp);
      if (spacing_factor < 0.0)
        error->all(FLERR, iarg + 1, "Fix gsph/reference: spacing must be >= 0, not {}", val);
    } else if (kw == "shape") {
      shape_quadratic = strcmp(val, "quadratic") == 0 ? 1 : 0;
      store_shape = shape_quadratic || utils::logical(FLERR, val, false, lmp) ? 1 : 0;
    } else if (kw == "shape/support") {
      shape_support = utils::numeric(FLERR, val, false, lmp);
      if (shape_support < 1.0)
        error->all(FLERR, iarg + 1, "Fix gsph/reference: shape/support must be >= 1, not {}", val);
    } else if (kw == "blend") {
      blend = utils::inumeric(FLERR, val, false, lmp);
      if (blend < 0) error->all(FLERR, iarg + 1, "Fix gsph/reference: blend must be >= 0");
    } else if (kw == "cells") {
      cell_pullback =
          GSPH::choice(error, "Fix gsph/reference", iarg + 1, kw, val, {"current", "pullback"});
    } else if (kw == "remap") {
      remap = GSPH::choice(error, "Fix gsph/reference", iarg + 1, kw, val, {"none", "field"});
    } else if (kw == "rcond") {
      rcond_min = utils::numeric(FLERR, val, false, lmp);
      if (rcond_min <= 0.0 || rcond_min >= 1.0)
        error->all(FLERR, iarg + 1, "Fix gsph/reference: rcond must be in (0,1)");
    } else {
      error->all(FLERR, iarg, "Unknown fix gsph/reference keyword: {}", kw);
    }
    iarg += 2;
  }
  if (kernel_style == UPDATED && every == 0 && adaptive == 0.0)
    error->all(FLERR, "Fix gsph/reference: kernel updated needs every > 0 or adaptive > 0");
  if (remap && kernel_style != UPDATED)
    error->all(FLERR,
               "Fix gsph/reference: remap field needs kernel updated (the only kernel whose "
               "resets keep the deformation)");
  if (blend > 0 && kernel_style != UPDATED)
    error->all(FLERR,
               "Fix gsph/reference: blend needs kernel updated (the only kernel with resets "
               "between steps)");

  restart_global = 1;
  restart_peratom = 1;
  vector_flag = 1;
  size_vector = 7;
  extvector = 0;
  peratom_flag = 1;    // f_ID per atom: the reference cell volume (quadrature weight)
  size_peratom_cols = 0;
  peratom_freq = 1;
  comm_forward = 11;
  maxexchange_dynamic = 1;

  work = new GSPH::SmoothingWork();
  FixGSPHReference::grow_arrays(atom->nmax);
  grow_partners(8);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) FixGSPHReference::set_arrays(i);
}

/* ---------------------------------------------------------------------- */

FixGSPHReference::~FixGSPHReference()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(npartner);
  memory->destroy(partner);
  memory->destroy(bgrad);
  memory->destroy(facc);
  memory->destroy(wvol);
  memory->destroy(r0);
  memory->destroy(ownid);
  memory->destroy(nshape);
  memory->destroy(dacc);
  memory->destroy(fjump);
  memory->destroy(pindex);
  delete work;
}

/* ---------------------------------------------------------------------- */

int FixGSPHReference::setmask()
{
  return PRE_FORCE | POST_NEIGHBOR | MIN_PRE_FORCE | MIN_POST_NEIGHBOR |
      (blend > 0 ? PRE_REVERSE : 0);
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::init()
{
  if (!force->pair || !force->pair_match("^gsph", 0))
    error->all(FLERR, "Fix gsph/reference requires pair_style gsph");
  if (modify->get_fix_by_style("^gsph/reference").size() > 1)
    error->all(FLERR, "Only one fix gsph/reference may be defined");
  if (update->whichflag == 2) check_minimize();
  if (!built) adopt_deformation();

  const double rinit = max_initial_radius();
  cutlist = listfactor * rinit;
  // a grown support must still leave room for the cell within the candidate radius
  rcap = support_cap > 0.0 ? support_cap * rinit : 0.5 * cutlist;
  if ((grow_support == 1 || (grow_support == 2 && support_cap > 0.0)) && rcap >= cutlist)
    error->all(FLERR,
               "Fix gsph/reference: support cap {} must stay below the search factor {} (the "
               "cells need room within the search radius)",
               support_cap, listfactor);
  if (cutlist > force->pair->cutforce)
    error->all(FLERR,
               "Fix gsph/reference: search radius {} exceeds the pair cutoff {}; raise pair_style "
               "gsph cutfactor above {}",
               cutlist, force->pair->cutforce, listfactor);

  walls.clear();
  for (auto *f : modify->get_fix_by_style("^gsph/wall")) {
    auto *w = dynamic_cast<FixGSPHWall *>(f);
    if (w && w->holds_centre()) walls.push_back(w);
    if (w) allwalls.push_back(w);
  }

  // + skin: the entries kept at a reneighboring serve the resets until the next one (build())
  auto *req = neighbor->add_request(this, NeighConst::REQ_FULL | NeighConst::REQ_OCCASIONAL);
  req->set_cutoff(cutlist + neighbor->skin);
}

/* ----------------------------------------------------------------------
   A fix defined after an earlier one ran (unfix and fix again, e.g. to change its settings)
   finds the atoms deformed. Their F, volume and stress would otherwise be dropped: the first
   build would take the deformed shape for an undeformed one. F and the current volume become
   this fix's accumulated deformation and reference volume, as at a reset; the initial support
   radius is estimated from the grown one.
------------------------------------------------------------------------- */

void FixGSPHReference::adopt_deformation()
{
  const double *const *F = atom->smd_data_9;
  bigint nlocal_adopted = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || r0[i] > 0.0) continue;
    bool identity = true;
    for (int k = 0; k < NF; k++) identity = identity && F[i][k] == ((k % 4 == 0) ? 1.0 : 0.0);
    if (identity) continue;
    for (int k = 0; k < NF; k++) facc[i][k] = F[i][k];
    if (atom->rho[i] > 0.0) atom->vfrac[i] = atom->rmass[i] / atom->rho[i];
    if (grow_support == 1) r0[i] = atom->radius[i] / MAX(1.0, GSPH::largest_stretch(F[i]));
    nlocal_adopted++;
  }
  bigint nadopted = 0;
  MPI_Allreduce(&nlocal_adopted, &nadopted, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (nadopted > 0 && comm->me == 0)
    utils::logmesg(lmp,
                   "Fix gsph/reference {}: {} atoms carry a deformation from an earlier "
                   "reference; it becomes this fix's accumulated deformation (a reset at the "
                   "current configuration)\n",
                   id, nadopted);
}

/* ----------------------------------------------------------------------
   largest initial support radius of the group (supports may have grown since): cutoffs set
   from it are the same after a restart as in the uninterrupted run
------------------------------------------------------------------------- */

double FixGSPHReference::max_initial_radius() const
{
  double rone = 0.0, rmax = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) rone = MAX(rone, r0[i] > 0.0 ? r0[i] : atom->radius[i]);
  MPI_Allreduce(&rone, &rmax, 1, MPI_DOUBLE, MPI_MAX, world);
  return rmax;
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::init_list(int, NeighList *ptr)
{
  list = ptr;
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::setup_post_neighbor()
{
  // a run's setup sorts the atoms and resets neighbor->ncalls, which stamps the compact list:
  // a stamp from an earlier run could match again with other atom indices
  comp_stamp = -1;
  if (!built) return;
  // delete_atoms renumbers the IDs of an atomic system unless 'compress no' (stores_ids does
  // not stop it there): the rows would then name other atoms
  for (int i = 0; i < atom->nlocal; i++)
    if (npartner[i] > 0 && ownid[i] != atom->tag[i])
      error->one(FLERR,
                 "Fix gsph/reference: atom {} had ID {} when its partners were stored: atom IDs "
                 "were renumbered (delete_atoms does so unless 'compress no')",
                 atom->tag[i], ownid[i]);
  resolve();
}

/* ----------------------------------------------------------------------
   the first force evaluation of a run must already see the reference data
------------------------------------------------------------------------- */

void FixGSPHReference::setup_pre_force(int)
{
  if (!built) {
    build();
  } else if (maxpartner_seen == 0) {
    // restarted: the rows came from the restart file (f_ID[3] = their most partners)
    int mp = 0;
    for (int i = 0; i < atom->nlocal; i++) mp = MAX(mp, npartner[i]);
    MPI_Allreduce(&mp, &maxpartner_seen, 1, MPI_INT, MPI_MAX, world);
  }
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::post_neighbor()
{
  resolve();
}

/* ----------------------------------------------------------------------
   minimize: the reference built at its setup (if no run built it) stays fixed through the
   iterations, which are not time steps; the energy is then a function of the positions only
------------------------------------------------------------------------- */

void FixGSPHReference::min_post_neighbor()
{
  resolve();
}

void FixGSPHReference::check_minimize()
{
  // the Eulerian kernel rebuilds at every evaluation, and a model with history would advance
  // it at every line-search trial: neither has an energy of the positions to minimize
  if (kernel_style == EULERIAN)
    error->all(FLERR, "Fix gsph/reference: minimize needs kernel updated or total, not eulerian");
  for (auto *f : modify->get_fix_by_style("^gsph/material$")) {
    auto *mat = dynamic_cast<FixGSPHMaterial *>(f);
    if (mat && mat->nhistory() > 0)
      error->all(FLERR,
                 "Fix gsph/reference: minimize needs path-independent materials, but fix {} ({}) "
                 "keeps history; relax with run and fix viscous instead",
                 mat->id, mat->model->name());
  }
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::pre_force(int)
{
  if (kernel_style == EULERIAN) {
    reset_reference();
  } else if (kernel_style == UPDATED) {
    bool due = (every > 0) && (update->ntimestep - last_reset >= every);
    if (adaptive > 0.0 && maxdev > adaptive) due = true;
    if (due && blend > 0)
      blended_reset();
    else if (due)
      reset_reference();
  }
}

/* ----------------------------------------------------------------------
   reset with the force jump kept: fjump = (force of the old reference, with what is left of
   an earlier jump) - (force of the new one), both at the current positions, faded out by
   pre_reverse over the next blend steps. A sudden jump kicks the patterns that the new
   shape functions are built on (the sticking billet's crowded rows), and each reset would
   feed them.
------------------------------------------------------------------------- */

void FixGSPHReference::blended_reset()
{
  const int nlocal = atom->nlocal;
  const double phi = blend_weight();
  for (int i = 0; i < nlocal; i++)
    for (int a = 0; a < 3; a++) fjump[i][a] *= phi;
  // pre_force fixes before this one may have added forces already
  const size_t nall3 = 3 * static_cast<size_t>(nlocal + atom->nghost);
  double *f = atom->f[0];
  buf_f.assign(f, f + nall3);
  add_pair_forces(1.0);
  reset_reference();
  add_pair_forces(-1.0);
  std::copy(buf_f.begin(), buf_f.end(), atom->f[0]);
  blend_start = update->ntimestep;
}

/* ----------------------------------------------------------------------
   fjump += sign x the pair forces of the current reference at the current positions
------------------------------------------------------------------------- */

void FixGSPHReference::add_pair_forces(double sign)
{
  const size_t nall3 = 3 * static_cast<size_t>(atom->nlocal + atom->nghost);
  double *f = atom->f[0];
  std::fill(f, f + nall3, 0.0);
  static_cast<PairGSPH *>(force->pair)->compute_forces_only();
  comm->reverse_comm();    // partner forces on ghosts belong to their owners
  for (int i = 0; i < atom->nlocal; i++)
    for (int a = 0; a < 3; a++) fjump[i][a] += sign * f[3 * i + a];
}

/* ----------------------------------------------------------------------
   weight of the last jump at this step: 1 at its reset, falling linearly to 0 after blend
------------------------------------------------------------------------- */

double FixGSPHReference::blend_weight() const
{
  if (blend_start < 0) return 0.0;
  const bigint k = update->ntimestep - blend_start;
  if (k < 0 || k >= blend) return 0.0;
  return 1.0 - static_cast<double>(k) / blend;
}

/* ----------------------------------------------------------------------
   a run's first forces (after a restart within a fade, too) carry the jump like any step's
------------------------------------------------------------------------- */

void FixGSPHReference::setup_pre_reverse(int eflag, int vflag)
{
  pre_reverse(eflag, vflag);
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::pre_reverse(int, int)
{
  const double phi = blend_weight();
  if (phi == 0.0) return;
  double **f = atom->f;
  for (int i = 0; i < atom->nlocal; i++)
    for (int a = 0; a < 3; a++) f[i][a] += phi * fjump[i][a];
}

/* ----------------------------------------------------------------------
   fold the deformation since the last reset into facc and the volumes
   (the paper's rule V <- det(F_rel) V), then rebuild at the current positions
------------------------------------------------------------------------- */

void FixGSPHReference::reset_reference()
{
  if (remap) remap_positions();
  const int nlocal = atom->nlocal;
  double *vfrac = atom->vfrac;
  for (int i = 0; i < nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || npartner[i] == 0) continue;
    // one pass gives F_rel and, with the stabilization, the approximant's deviation
    double Fr[NF], Fn[NF], dn[3];
    GSPH::gather_any(domain->dimension, false, store_shape, i, npartner[i], pindex[i], bgrad[i],
                     store_shape ? nshape[i] : nullptr, atom->x[0], nullptr, Fr, nullptr, dn);
    GSPH::mul3(Fr, facc[i], Fn);
    for (int k = 0; k < NF; k++) facc[i][k] = Fn[k];
    const double J = GSPH::det3(Fr);
    if (!(J > 0.0))
      error->one(FLERR, "Fix gsph/reference: atom {} has det(F) = {} at the reference reset",
                 atom->tag[i], J);
    vfrac[i] *= J;
    // carry the non-affine nodal deviation over the reset, so the pair stabilization keeps
    // restoring spurious patterns that formed before it (the new reference would hide them)
    if (store_shape)
      for (int a = 0; a < 3; a++) dacc[i][a] -= dn[a];
    // the kernel support follows the largest stretch, so stretched regions keep enough
    // neighbours for a well-conditioned linear MLS fit
    // With a cap at r0 the radius is r0 whatever the stretch (MIN(r0 MAX(1, s), r0) = r0,
    // also for a NaN s): the SVD would not change it
    if (grow_support == 1 && rcap <= r0[i]) {
      atom->radius[i] = r0[i];
    } else if (grow_support == 1) {
      const double smax = GSPH::largest_stretch(Fn);
      atom->radius[i] = MIN(r0[i] * MAX(1.0, smax), MAX(rcap, r0[i]));
    }
  }
  if (remap) {
    double **x = atom->x;
    for (int i = 0; i < nlocal; i++)
      for (int a = 0; a < 3; a++) x[i][a] = buf_xr[3 * i + a];
    comm->forward_comm();    // the ghosts' positions feed the new reference
  }
  build();
}

/* ----------------------------------------------------------------------
   The MLS approximant does not interpolate: a particle's position is a nodal parameter, and
   its material point X_I is at x_h(X_I) = sum_J N_J(X_I) x_J (old reference). Where the
   field is steep (sticking corners) the two differ, and a reset that takes the parameters as
   the new reference shifts the material. Move each free particle to x_h(X_I) first.
------------------------------------------------------------------------- */

void FixGSPHReference::remap_positions()
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  buf_xr.assign(3 * static_cast<size_t>(nlocal), 0.0);
  std::vector<double> N;
  // the ghosts' F_acc (support metric) are only current right after a build
  if (grow_support == 2) comm->forward_comm(this);
  for (int i = 0; i < nlocal; i++) {
    for (int a = 0; a < 3; a++) buf_xr[3 * i + a] = x[i][a];
    if (!(atom->mask[i] & groupbit) || npartner[i] == 0) continue;
    bool held = false;
    for (auto *w : allwalls) held = held || w->holds(i);
    if (held) continue;
    // keep the parameter where the old fit is singular
    if (!field_shape(i, ORIGIN, N)) continue;
    field_value(i, N, &buf_xr[3 * i]);
  }
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::field_value(int i, const std::vector<double> &N, double xh[3]) const
{
  double **x = atom->x;
  double d[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < npartner[i]; k++) {
    const int j = pindex[i][k];
    for (int a = 0; a < 3; a++) d[a] += N[k] * (x[j][a] - x[i][a]);
  }
  for (int a = 0; a < 3; a++) xh[a] = x[i][a] + d[a];
}

/* ---------------------------------------------------------------------- */

bool FixGSPHReference::field_shape(int i, const double d[3], std::vector<double> &N)
{
  double **x0 = atom->x0;
  const double *vfrac = atom->vfrac, *radius = atom->radius;
  const bool metric = (grow_support == 2);
  const int np = npartner[i];
  fs_rel.resize(3 * static_cast<size_t>(np));
  fs_vol.resize(np);
  fs_rad.resize(np);
  N.resize(np);
  if (metric) fs_G.resize(9 * static_cast<size_t>(np));
  for (int k = 0; k < np; k++) {
    const int j = pindex[i][k];
    double r[3] = {x0[j][0] - x0[i][0], x0[j][1] - x0[i][1], x0[j][2] - x0[i][2]};
    domain->minimum_image(FLERR, r);
    for (int a = 0; a < 3; a++) fs_rel[3 * k + a] = r[a];
    fs_vol[k] = vfrac[j];
    fs_rad[k] = radius[j];
    if (metric) GSPH::support_metric(facc[j], &fs_G[9 * static_cast<size_t>(k)], support_cap);
  }
  GSPH::MLSNodes nodes{};
  nodes.n = np;
  nodes.x = reinterpret_cast<const double(*)[3]>(fs_rel.data());
  nodes.vol = fs_vol.data();
  nodes.R = fs_rad.data();
  if (metric) nodes.G = reinterpret_cast<const double(*)[9]>(fs_G.data());
  return GSPH::mls_shape(domain->dimension, d, nodes, radius[i], N.data(), nullptr, nullptr,
                         rcond_min) == GSPH::MLS_OK;
}

/* ----------------------------------------------------------------------
   shape data in the current configuration, which becomes the reference
------------------------------------------------------------------------- */

void FixGSPHReference::build()
{
  const double t0 = platform::walltime();
  check_atoms();
  comm->forward_comm(this);    // ghosts need the volumes, radii and F_acc just updated

  const int nall = atom->nlocal + atom->nghost;
  pass.dim = domain->dimension;
  pass.metric = (grow_support == 2);
  pass.cut2 = cutlist * cutlist;
  support_extents(nall);
  candidate_list(nall);

  work->rcond_min = rcond_min;
  // partners go straight into the per-atom arrays; only those beyond the current maxpartner
  // wait in buf_pj/pb/pn (row, first entry in buf_ovrow) until the arrays have grown
  pass.mp_old = maxpartner;
  pass.maxlocal = 0;
  pass.maxkept = 0;
  buf_pj.clear();
  buf_pb.clear();
  buf_pn.clear();
  buf_ovrow.clear();
  for (int i = 0; i < atom->nlocal; i++) build_atom(i);

  update_cell_ratio();
  log_fallbacks();
  flush_overflow();
  set_reference_positions();

  if (pass.record) {
    comp_stamp = neighbor->ncalls;
    comp_nall = nall;
  }
  built = 1;
  last_reset = update->ntimestep;
  maxdev = 0.0;
  nresets++;
  reset_time += platform::walltime() - t0;
}

/* ----------------------------------------------------------------------
   every atom of the group needs a positive volume and support radius; the first build
   takes the initial support radius
------------------------------------------------------------------------- */

void FixGSPHReference::check_atoms()
{
  const double *vfrac = atom->vfrac;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const tagint *body = atom->molecule;
  tagint span[2] = {MAXTAGINT, MAXTAGINT};    // smallest body ID and minus the largest
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    span[0] = MIN(span[0], body[i]);
    span[1] = MIN(span[1], -body[i]);
    if (!(vfrac[i] > 0.0))
      error->one(FLERR, "GSPH atom {} has volume {}: set a positive volume (set ... volume)",
                 tag[i], vfrac[i]);
    if (r0[i] < 0.0) r0[i] = radius[i];
    if (!(radius[i] > 0.0))
      error->one(FLERR,
                 "GSPH atom {} has support radius {}: set a positive radius (data file column or "
                 "set ... diameter)",
                 tag[i], radius[i]);
  }
  // bodies that touch must not be bonded by a reset: with several, candidates are taken from
  // the particle's own body only (one body, the usual case, skips the test)
  tagint all[2];
  MPI_Allreduce(span, all, 2, MPI_LMP_TAGINT, MPI_MIN, world);
  pass.bodies = all[0] != MAXTAGINT && all[0] != -all[1];
}

/* ----------------------------------------------------------------------
   largest extent of every local and ghost atom's support (buf_ext) and, with support
   metric, its kernel metric G = F_acc^-1 (buf_G): the support is the image of the initial
   sphere, never narrower than it (GSPH::support_metric)
------------------------------------------------------------------------- */

void FixGSPHReference::support_extents(int nall)
{
  const double *radius = atom->radius;
  buf_ext.resize(nall);
  if (!pass.metric) {
    for (int j = 0; j < nall; j++) buf_ext[j] = radius[j];
    return;
  }
  buf_G.resize(9 * static_cast<size_t>(nall));
  for (int j = 0; j < nall; j++)
    buf_ext[j] =
        radius[j] * GSPH::support_metric(facc[j], &buf_G[9 * static_cast<size_t>(j)], support_cap);
}

/* ----------------------------------------------------------------------
   the candidate list of this build: the occasional list, or the compact list kept from it
------------------------------------------------------------------------- */

void FixGSPHReference::candidate_list(int nall)
{
  // The occasional list reaches search + skin (or further: without pair gsph's floor request
  // LAMMPS gives it the pair cutoff + skin, ~3x the atoms). Taken at a reneighboring step, the
  // entries within search + skin are kept per atom; every atom stays within skin/2 of that
  // position until the next reneighboring when that is checked every step, so later resets
  // before it scan only those: the same candidates in the same order.
  const bool steady = neighbor->dist_check && neighbor->every == 1 && neighbor->delay == 0;
  pass.use_comp = steady && comp_stamp == neighbor->ncalls && comp_nall == nall;
  pass.record = steady && !pass.use_comp && update->ntimestep == neighbor->lastcall;
  if (!pass.use_comp) neighbor->build_one(list);
  const double rc = (cutlist + neighbor->skin) * (1.0 + 1.0e-10);
  pass.rc2 = rc * rc;
  if (pass.record) {
    const int nlocal = atom->nlocal;
    comp_stamp = -1;    // valid only once complete
    comp_off.assign(nlocal + 1, 0);
    size_t total = 0;
    for (int i = 0; i < nlocal; i++) total += list->numneigh[i];
    // not value-initialised: only the kept entries are ever written or read
    if (comp_cap < total) {
      comp_j.reset(new int[total]);
      comp_cap = total;
    }
  }
}

/* ----------------------------------------------------------------------
   partners, gradients and weight of local atom i
------------------------------------------------------------------------- */

void FixGSPHReference::build_atom(int i)
{
  npartner[i] = 0;
  ownid[i] = atom->tag[i];
  if (pass.record) comp_off[i + 1] = comp_off[i];
  if (!(atom->mask[i] & groupbit)) return;
  int n = gather_candidates(i, pass.record);
  GSPH::MLSNodes nodes{};
  int status = 0;
  double wi = atom->vfrac[i];
  if (integration == SCNI) {
    // scni_atom fills the nodes after its reach filter; scni_gradients zeroes the rows of B
    // it fills itself (of the kept candidates only)
    if (buf_B.size() < 3 * static_cast<size_t>(n)) buf_B.resize(3 * static_cast<size_t>(n));
    status = scni_atom(i, n, nodes, wi);
  } else {
    nodes = candidate_nodes(n);
    buf_B.assign(3 * static_cast<size_t>(n), 0.0);
    status = GSPH::nodal_gradients(pass.dim, ORIGIN, nodes, atom->radius[i],
                                   reinterpret_cast<double(*)[3]>(buf_B.data()), *work);
  }
  check_mls_status(i, status, n);
  wvol[i] = wi;
  if (store_shape) shape_values(i, nodes, n);
  // drop partners with negligible gradients (e.g. nodes reached only from the tiny faces a
  // near-lattice splits its degenerate vertices into) and restore exact linear consistency,
  // sum_J B_J = 0 and sum_J X_J (x) B_J = I, by the least-norm correction B_J += L p_J
  if (buf_keep.size() < static_cast<size_t>(n)) buf_keep.resize(n);
  GSPH::prune_gradients(pass.dim, n, buf_cx.data(), buf_B.data(), buf_keep.data(), prune_tol,
                        store_shape ? buf_N.data() : nullptr);
  store_partners(i, n);
}

/* ----------------------------------------------------------------------
   all candidates of atom i within the search radius, i itself first, into buf_c*; returns
   their number; rec: record the compact list entries
------------------------------------------------------------------------- */

int FixGSPHReference::gather_candidates(int i, bool rec)
{
  // The buffers are sized once and filled by index, every neighbour written and then kept
  // or not by advancing the count: a push_back per value, and a branch per neighbour that is
  // in the search sphere at random, cost more than the search.
  const bool use_comp = pass.use_comp;
  const int *jlist = use_comp ? comp_j.get() + comp_off[i] : list->firstneigh[i];
  const int jnum = use_comp ? comp_off[i + 1] - comp_off[i] : list->numneigh[i];
  int *cj = rec ? comp_j.get() + comp_off[i] : nullptr;
  int mc = 0;
  const size_t cap = static_cast<size_t>(jnum) + 1;
  if (buf_cidx.size() < cap) {
    buf_cx.resize(3 * cap);
    buf_cvol.resize(cap);
    buf_cR.resize(cap);
    buf_cidx.resize(cap);
  }
  double *px = buf_cx.data();
  int *pi = buf_cidx.data();
  const double *xx = atom->x[0];
  const double *xi = atom->x[i];
  const double xi0 = xi[0], xi1 = xi[1], xi2 = xi[2];
  // locals, not the members: those are reloaded after every store
  const double c2 = pass.cut2, rc2 = pass.rc2;
  const int bit = groupbit;
  const int *mask = atom->mask;
  const tagint *body = atom->molecule;
  const tagint bi = body[i];
  px[0] = px[1] = px[2] = 0.0;
  pi[0] = i;
  int m = 1, nzero = 0;
  // the scan, compiled per dimension, recording, whether the group is all (every atom is in
  // it: no mask load) and whether it holds several bodies; the tests on these in the loop are
  // a fifth of its instructions
  auto scan = [&](auto d3c, auto recc, auto allc, auto bodc) {
    constexpr bool d3 = decltype(d3c)::value, rc = decltype(recc)::value;
    constexpr bool all = decltype(allc)::value, bod = decltype(bodc)::value;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double *xj = xx + 3 * static_cast<size_t>(j);
      const double dx = xj[0] - xi0, dy = xj[1] - xi1;
      const double dz = d3 ? xj[2] - xi2 : 0.0;
      const double r2 = dx * dx + dy * dy + dz * dz;
      px[3 * m] = dx;
      px[3 * m + 1] = dy;
      px[3 * m + 2] = dz;
      pi[m] = j;
      const int in = static_cast<int>(all || (mask[j] & bit) != 0) &
          static_cast<int>(!bod || body[j] == bi) & static_cast<int>(r2 < c2);
      nzero += in & static_cast<int>(r2 == 0.0);
      m += in;
      if (rc) {
        cj[mc] = j;
        mc += static_cast<int>(r2 < rc2);
      }
    }
  };
  using T = std::true_type;
  using F = std::false_type;
  const bool all = (bit == 1);    // group all has bit 1
  // the variant: dimension and recording at run time, the group and body tests as given
  auto pick = [&](auto allc, auto bodc) {
    if (pass.dim == 3 && !rec)
      scan(T(), F(), allc, bodc);
    else if (pass.dim == 3)
      scan(T(), T(), allc, bodc);
    else if (!rec)
      scan(F(), F(), allc, bodc);
    else
      scan(F(), T(), allc, bodc);
  };
  if (pass.bodies)
    pick(F(), T());
  else if (pass.dim == 3 && !rec && all)
    scan(T(), F(), T(), F());    // the usual reset of a 3d body: no group, no body tests
  else
    pick(F(), F());
  if (rec) comp_off[i + 1] = comp_off[i] + mc;
  // volumes, radii and metrics are copied by candidate_nodes, after the SCNI path has dropped
  // the candidates that cannot reach a face; their largest extent is taken there as well
  if (nzero)
    for (int c = 1; c < m; c++)
      if (px[3 * c] * px[3 * c] + px[3 * c + 1] * px[3 * c + 1] + px[3 * c + 2] * px[3 * c + 2] ==
          0.0)
        error->one(FLERR, "GSPH atoms {} and {} coincide at the reference reset", atom->tag[i],
                   atom->tag[pi[c]]);
  return m;
}

/* ----------------------------------------------------------------------
   the first n candidates in buf_c* as MLS nodes (relative to the atom): their volumes,
   radii and (support metric) metrics are copied from the atoms here
------------------------------------------------------------------------- */

GSPH::MLSNodes FixGSPHReference::candidate_nodes(int n)
{
  const int *pi = buf_cidx.data();
  const double *vfrac = atom->vfrac, *radius = atom->radius;
  double *pv = buf_cvol.data(), *pr = buf_cR.data();
  for (int c = 0; c < n; c++) {
    const int j = pi[c];
    pv[c] = vfrac[j];
    pr[c] = radius[j];
  }
  if (pass.metric) {
    std::vector<double> &cG = buf_cG;
    const std::vector<double> &Gall = buf_G;
    if (cG.size() < 9 * static_cast<size_t>(n)) cG.resize(9 * static_cast<size_t>(n));
    for (int c = 0; c < n; c++)
      for (int q = 0; q < 9; q++) cG[9 * c + q] = Gall[9 * static_cast<size_t>(pi[c]) + q];
  }
  return GSPH::MLSNodes{
      n, reinterpret_cast<const double(*)[3]>(buf_cx.data()), buf_cvol.data(), buf_cR.data(),
      pass.metric ? reinterpret_cast<const double(*)[9]>(buf_cG.data()) : nullptr};
}

/* ----------------------------------------------------------------------
   SCNI gradients of atom i from its n candidates into buf_B:
   returns the MLS status, the candidates kept (n, nodes) and the cell volume (wi)
------------------------------------------------------------------------- */

int FixGSPHReference::scni_atom(int i, int &n, GSPH::MLSNodes &nodes, double &wi)
{
  // the largest support extent among the candidates: the cell and its quadrature points
  // must leave room for it inside the search radius
  double rjmax = 0.0;
  for (int c = 0; c < n; c++) rjmax = MAX(rjmax, buf_ext[buf_cidx[c]]);
  const double cmax = scni_cell(i, n, cutlist - rjmax);
  n = faces_reach_filter(i, n, cmax, rjmax);
  nodes = candidate_nodes(n);
  int status = GSPH::scni_gradients(pass.dim, buf_cell, nodes, atom->radius[i],
                                    reinterpret_cast<double(*)[3]>(buf_B.data()), *work);
  wi = buf_cell.volume;
  if (status == GSPH::MLS_TOO_FEW || status == GSPH::MLS_ILL_CONDITIONED)
    status = nodal_fallback(i, n, nodes);
  return status;
}

/* ----------------------------------------------------------------------
   smoothing cell of atom i (buf_cell) among its n candidates, no cell that a second widened
   try gives reaching beyond max_extent; returns the largest distance of a face centroid from
   the atom
------------------------------------------------------------------------- */

double FixGSPHReference::scni_cell(int i, int n, double max_extent)
{
  const int dim = pass.dim;
  const tagint *tag = atom->tag;
  // surface cells are bounded by the deformed initial cell F_acc (cube of the initial
  // spacing), which is exact on a lattice and follows the material afterwards
  const double *Fa = facc[i];
  const double detF = GSPH::det3(Fa);
  const double s0 = std::pow(atom->vfrac[i] / detF, 1.0 / dim);
  double Finv[9];
  GSPH::inv3(Fa, Finv);
  GSPH::VoronoiCell &cell = buf_cell;
  // walls that hold particle centres bound the body: their planes clip the cells within reach
  // (a held particle keeps the half of its cell inside the body)
  work->clip.clear();
  for (auto *w : walls) {
    double n[3], c;
    w->body_plane(n, c);
    const double *xi = atom->x[i];
    const double dist = c - (n[0] * xi[0] + n[1] * xi[1] + n[2] * xi[2]);
    if (dist >= atom->radius[i]) continue;
    work->clip.insert(work->clip.end(), {n[0], n[1], n[2], dist});
  }
  const double(*cx)[3] = reinterpret_cast<const double(*)[3]>(buf_cx.data() + 3);
  // pullback: Voronoi cells of a strongly stretched arrangement (rows 30 times closer than
  // columns in the squeezed billet) degenerate; build the cell among the candidates pulled back
  // to about the initial arrangement, y = F_acc^-1 x, and map it forward. Otherwise optionally
  // no thinner surface-cell test than the particles around are apart: F_acc can be, after many
  // resets at large distortion, and would clip interior cells
  const int status = cell_pullback
      ? GSPH::voronoi_cell_pulled_back(dim, n - 1, cx, Fa, 0.5 * s0, cell, *work, spacing_factor,
                                       max_extent)
      : GSPH::voronoi_cell_deformed(dim, ORIGIN, n - 1, cx, Finv, 0.5 * s0, cell, *work, nullptr,
                                    spacing_factor, max_extent);
  if (status != 0)
    error->one(FLERR, "Fix gsph/reference: Voronoi cell of atom {} failed (code {})", tag[i],
               status);
  double cmax = 0.0, cmin = std::numeric_limits<double>::infinity();
  for (const auto &f : cell.faces) {
    const double r = std::sqrt(f.c[0] * f.c[0] + f.c[1] * f.c[1] + f.c[2] * f.c[2]);
    cmax = MAX(cmax, r);
    cmin = MIN(cmin, r);
  }
  // a kernel that covers none of the particle's own quadrature points leaves its motion out
  // of every smoothed gradient: no stiffness, the particle would drift freely
  if (!cell.faces.empty() && cmin >= atom->radius[i])
    error->one(FLERR,
               "Fix gsph/reference: support radius {} of atom {} reaches none of its cell's "
               "quadrature points (the nearest at {}): the particle would carry no stiffness; "
               "set a larger radius (half the diameter, usually about 2 particle spacings)",
               atom->radius[i], tag[i], cmin);
  return cmax;
}

/* ----------------------------------------------------------------------
   keep only the candidates whose kernel can reach a face centroid (within cmax): the MLS
   sums at every face then run over tens of nodes instead of the whole search sphere.
   Returns how many of the n are kept, compacted to the front of buf_c*; checks, with rjmax
   the largest support extent among them, that every node whose kernel covers a face centroid
   is among the candidates of atom i
------------------------------------------------------------------------- */

int FixGSPHReference::faces_reach_filter(int i, int n, double cmax, double rjmax)
{
  // Every candidate is copied down and kept by advancing the count (kept at random: a
  // branch here mispredicts); only positions and indices, the rest follows in candidate_nodes
  double *cx = buf_cx.data();
  int *cidx = buf_cidx.data();
  const double *ext = buf_ext.data();
  int m = 0;
  // the quadratic shape values at the particle reach qreach x each support
  const double qreach = shape_quadratic ? shape_support : 0.0;
  for (int c = 0; c < n; c++) {
    const double p0 = cx[3 * c], p1 = cx[3 * c + 1], p2 = cx[3 * c + 2];
    const int j = cidx[c];
    const double lim = MAX(cmax + ext[j], qreach * ext[j]);
    cx[3 * m] = p0;
    cx[3 * m + 1] = p1;
    cx[3 * m + 2] = p2;
    cidx[m] = j;
    m += static_cast<int>(p0 * p0 + p1 * p1 + p2 * p2 < lim * lim);
  }
  if (qreach * rjmax > cutlist * (1.0 + 1.0e-12))
    error->one(FLERR,
               "Fix gsph/reference: the quadratic shape values of atom {} need neighbours within "
               "shape/support {} x support radius {}, beyond the search radius {}: raise "
               "fix gsph/reference search (and pair_style gsph cutfactor)",
               atom->tag[i], shape_support, rjmax, cutlist);
  if (cmax + rjmax > cutlist * (1.0 + 1.0e-12))
    // a support under twice the cell's reach is most likely set too small (diameter taken as
    // the particle size): say that rather than only asking for a wider search
    error->one(FLERR,
               "Fix gsph/reference: cell of atom {} reaches {} from it; with support radius {} "
               "its quadrature points need neighbours beyond the search radius {}: raise "
               "fix gsph/reference search (and pair_style gsph cutfactor){}",
               atom->tag[i], cmax, rjmax, cutlist,
               rjmax < 2.0 * cmax ? ", or the support radius: it is half the diameter (set ... "
                                    "diameter), usually about 2 particle spacings"
                                  : "");
  return m;
}

/* ----------------------------------------------------------------------
   a face centroid of a badly distorted surface cell cannot be fitted: atom i takes the MLS
   gradient at its own position (still linearly exact), with the supports of its candidates
   widened for this one fit if even that is degenerate (all candidates again, not only those
   that reach the faces); counted and logged. Returns the status, the candidates (n, nodes)
------------------------------------------------------------------------- */

int FixGSPHReference::nodal_fallback(int i, int &n, GSPH::MLSNodes &nodes)
{
  n = gather_candidates(i, false);
  nodes = candidate_nodes(n);
  buf_B.assign(3 * static_cast<size_t>(n), 0.0);
  int status = 0;
  for (int widen = 0; widen < 4; widen++) {
    status = GSPH::nodal_gradients(pass.dim, ORIGIN, nodes, atom->radius[i] * (1 << widen),
                                   reinterpret_cast<double(*)[3]>(buf_B.data()), *work);
    if (status == GSPH::MLS_OK) break;
    for (int c = 0; c < n; c++) buf_cR[c] = MIN(2.0 * buf_cR[c], cutlist);
  }
  if (status == GSPH::MLS_OK) nfallback_local++;
  return status;
}

/* ----------------------------------------------------------------------
   error out on a failed gradient of atom i (n candidates)
------------------------------------------------------------------------- */

void FixGSPHReference::check_mls_status(int i, int status, int n)
{
  const tagint *tag = atom->tag;
  if (status == GSPH::MLS_TOO_FEW)
    error->one(FLERR,
               "Fix gsph/reference: atom {} has too few neighbours ({}) for linear MLS shape "
               "functions at its quadrature points: increase the support radius",
               tag[i], n - 1);
  if (status == GSPH::MLS_ILL_CONDITIONED)
    error->one(FLERR,
               "Fix gsph/reference: MLS moment matrix near atom {} is ill-conditioned (rcond < "
               "{}): neighbours are (nearly) collinear/coplanar; increase the support radius",
               tag[i], rcond_min);
  if (status != 0)
    error->one(FLERR, "Fix gsph/reference: shape functions of atom {} failed (code {})", tag[i],
               status);
}

/* ----------------------------------------------------------------------
   shape values N_J(X_I) of the n candidates of atom i (buf_N), for the stabilization
------------------------------------------------------------------------- */

void FixGSPHReference::shape_values(int i, const GSPH::MLSNodes &nodes, int n)
{
  buf_N.assign(n, 0.0);
  double rc = 0.0;
  // quadratic (over wider supports) where the neighbourhood carries it, else (corners, edges
  // of a lattice) the linear basis
  if (shape_quadratic) {
    buf_Rq.assign(nodes.R, nodes.R + n);
    for (auto &r : buf_Rq) r *= shape_support;
    GSPH::MLSNodes qn = nodes;
    qn.R = buf_Rq.data();
    if (GSPH::mls_shape_quadratic(pass.dim, ORIGIN, qn, shape_support * atom->radius[i],
                                  buf_N.data(), &rc, rcond_min) == GSPH::MLS_OK)
      return;
    nlinear_local++;
  }
  const int st = GSPH::mls_shape(pass.dim, ORIGIN, nodes, atom->radius[i], buf_N.data(), nullptr,
                                 &rc, rcond_min);
  if (st != GSPH::MLS_OK)
    error->one(FLERR, "Fix gsph/reference: MLS shape functions at atom {} failed (code {})",
               atom->tag[i], st);
}

/* ----------------------------------------------------------------------
   the kept candidates of atom i with a nonzero gradient or shape value become its partners:
   the first maxpartner (as at the start of the build) into its rows, the rest into buf_p*
------------------------------------------------------------------------- */

void FixGSPHReference::store_partners(int i, int n)
{
  const int mp_old = pass.mp_old;
  const tagint *tag = atom->tag;
  const std::vector<double> &B = buf_B, &Nbuf = buf_N;
  const std::vector<char> &keep = buf_keep;
  const std::vector<int> &cidx = buf_cidx;
  std::vector<int> &pj = buf_pj, &ovrow = buf_ovrow;
  std::vector<double> &pb = buf_pb, &pn = buf_pn;
  int np = 0;
  // rows in locals: the member pointers would be reloaded after every store
  tagint *prow = partner[i];
  int *irow = pindex[i];
  double *brow = bgrad[i];
  double *nrow = store_shape ? nshape[i] : nullptr;
  for (int c = 0; c < n; c++) {
    const double *b = &B[3 * c];
    const double nv = store_shape ? Nbuf[c] : 0.0;
    if (!keep[c]) continue;
    if (b[0] == 0.0 && b[1] == 0.0 && b[2] == 0.0 && nv == 0.0) continue;
    const int j = cidx[c];
    if (np < mp_old) {
      prow[np] = tag[j];
      irow[np] = j;
      double *bg = brow + 3 * np;
      bg[0] = b[0];
      bg[1] = b[1];
      bg[2] = b[2];
      if (nrow) nrow[np] = nv;
    } else {
      if (np == mp_old) {
        ovrow.push_back(i);
        ovrow.push_back(static_cast<int>(pj.size()));
      }
      pj.push_back(j);
      pb.insert(pb.end(), b, b + 3);
      if (store_shape) pn.push_back(nv);
    }
    np++;
  }
  npartner[i] = np;
  pass.maxlocal = MAX(pass.maxlocal, np);
  pass.maxkept = MAX(pass.maxkept, n);
}

/* ----------------------------------------------------------------------
   cells vs particle volumes: below 1 the particles crowd closer than their volumes allow
   (compaction that F does not see); pair_style gsph weight decides which one carries stress
------------------------------------------------------------------------- */

void FixGSPHReference::update_cell_ratio()
{
  const double *vfrac = atom->vfrac;
  const int *mask = atom->mask;
  double vs[2] = {0.0, 0.0}, vs_all[2];
  for (int i = 0; i < atom->nlocal; i++)
    if ((mask[i] & groupbit) && npartner[i] > 0) {
      vs[0] += wvol[i];
      vs[1] += vfrac[i];
    }
  MPI_Allreduce(vs, vs_all, 2, MPI_DOUBLE, MPI_SUM, world);
  cell_ratio = vs_all[1] > 0.0 ? vs_all[0] / vs_all[1] : 1.0;
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::log_fallbacks()
{
  bigint nfb = nfallback_local, nfb_all = 0;
  MPI_Allreduce(&nfb, &nfb_all, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  nfallback_local = 0;
  if (shape_quadratic) {
    MPI_Allreduce(&nlinear_local, &nlinear, 1, MPI_LMP_BIGINT, MPI_SUM, world);
    nlinear_local = 0;
  }
  if (nfb_all > 0) {
    nfallback += nfb_all;
    if (comm->me == 0)
      utils::logmesg(lmp,
                     "fix gsph/reference: {} particle(s) used the nodal gradient at step {} "
                     "(SCNI quadrature points of distorted surface cells not fittable)\n",
                     nfb_all, update->ntimestep);
  }
}

/* ----------------------------------------------------------------------
   grow the rows to the most partners of any atom and move the waiting ones in
------------------------------------------------------------------------- */

void FixGSPHReference::flush_overflow()
{
  const int mp_old = pass.mp_old;
  const tagint *tag = atom->tag;
  const std::vector<int> &pj = buf_pj, &ovrow = buf_ovrow;
  const std::vector<double> &pb = buf_pb, &pn = buf_pn;
  int loc[2] = {pass.maxlocal, pass.maxkept}, all[2] = {0, 0};
  MPI_Allreduce(loc, all, 2, MPI_INT, MPI_MAX, world);
  const int maxall = all[0];
  maxpartner_seen = MAX(maxpartner_seen, maxall);
  // Grown rows get room for what the kept candidates could become, up to 1.5x: the first
  // reset of a lattice splits its degenerate Voronoi vertices (57 -> 81 partners in 3D), and
  // regrowing every row then (new arrays, the overflow copied in) cost a third of that reset.
  // grow_partners keeps the first min(npartner, mp_old) entries of every row
  if (maxall > maxpartner) grow_partners(MAX(maxall, MIN(all[1], (3 * maxall + 1) / 2)));
  for (size_t r = 0; r < ovrow.size(); r += 2) {
    const int i = ovrow[r], first = ovrow[r + 1];
    for (int k = mp_old; k < npartner[i]; k++) {
      const int q = first + k - mp_old;
      const int j = pj[q];
      partner[i][k] = tag[j];
      pindex[i][k] = j;
      for (int c = 0; c < 3; c++) bgrad[i][3 * k + c] = pb[3 * static_cast<size_t>(q) + c];
      if (store_shape) nshape[i][k] = pn[q];
    }
  }
}

/* ----------------------------------------------------------------------
   the current positions become the reference (x0)
------------------------------------------------------------------------- */

void FixGSPHReference::set_reference_positions()
{
  double **x = atom->x;
  double **x0 = atom->x0;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit)
      for (int c = 0; c < 3; c++) x0[i][c] = x[i][c];
  // ghosts carry the new reference too (their owners set theirs in this same call)
  for (int i = nlocal; i < nlocal + atom->nghost; i++)
    if (mask[i] & groupbit)
      for (int c = 0; c < 3; c++) x0[i][c] = x[i][c];
}

/* ----------------------------------------------------------------------
   map partner tags to local/ghost indices, nearest periodic image
------------------------------------------------------------------------- */

void FixGSPHReference::resolve()
{
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    for (int k = 0; k < npartner[i]; k++) {
      int j = atom->map(partner[i][k]);
      if (j < 0)
        error->one(FLERR,
                   "Fix gsph/reference: partner {} of atom {} is no longer within the ghost cutoff "
                   "(or was lost through a non-periodic boundary, or deleted): reset the reference "
                   "more often (every/adaptive) or raise pair_style gsph cutfactor",
                   partner[i][k], atom->tag[i]);
      pindex[i][k] = domain->closest_image(i, j);
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::grow_partners(int newmax)
{
  // memory->grow would reshuffle rows of a 2d array whose width changes: copy explicitly
  const int nmax = MAX(nmax_local, 1);
  tagint **p2 = nullptr;
  double **b2 = nullptr;
  int **i2 = nullptr;
  double **n2 = nullptr;
  if (store_shape) memory->create(n2, nmax, newmax, "gsph/reference:nshape");
  memory->create(p2, nmax, newmax, "gsph/reference:partner");
  memory->create(b2, nmax, 3 * newmax, "gsph/reference:bgrad");
  memory->create(i2, nmax, newmax, "gsph/reference:pindex");
  if (partner && npartner) {
    for (int i = 0; i < atom->nlocal && i < nmax; i++) {
      const int np = MAX(0, MIN(npartner[i], maxpartner));
      for (int k = 0; k < np; k++) {
        p2[i][k] = partner[i][k];
        i2[i][k] = pindex[i][k];
      }
      memcpy(b2[i], bgrad[i], 3 * np * sizeof(double));
      if (store_shape && nshape) memcpy(n2[i], nshape[i], np * sizeof(double));
    }
  }
  memory->destroy(nshape);
  nshape = n2;
  memory->destroy(partner);
  memory->destroy(bgrad);
  memory->destroy(pindex);
  partner = p2;
  bgrad = b2;
  pindex = i2;
  maxpartner = newmax;
  maxexchange = 4 + (4 + store_shape) * maxpartner + peratom_fixed();
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::grow_arrays(int nmax)
{
  memory->grow(npartner, nmax, "gsph/reference:npartner");
  memory->grow(partner, nmax, maxpartner, "gsph/reference:partner");
  memory->grow(bgrad, nmax, 3 * maxpartner, "gsph/reference:bgrad");
  memory->grow(pindex, nmax, maxpartner, "gsph/reference:pindex");
  if (store_shape) {
    memory->grow(nshape, nmax, maxpartner, "gsph/reference:nshape");
    memory->grow(dacc, nmax, 3, "gsph/reference:dacc");
  }
  memory->grow(facc, nmax, NF, "gsph/reference:facc");
  if (blend > 0) memory->grow(fjump, nmax, 3, "gsph/reference:fjump");
  memory->grow(wvol, nmax, "gsph/reference:wvol");
  memory->grow(r0, nmax, "gsph/reference:r0");
  memory->grow(ownid, nmax, "gsph/reference:ownid");
  vector_atom = wvol;
  nmax_local = nmax;
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::copy_arrays(int i, int j, int)
{
  const int np = npartner[i];
  npartner[j] = np;
  for (int k = 0; k < np; k++) {
    partner[j][k] = partner[i][k];
    pindex[j][k] = pindex[i][k];
  }
  memcpy(bgrad[j], bgrad[i], 3 * np * sizeof(double));
  if (store_shape) {
    memcpy(nshape[j], nshape[i], np * sizeof(double));
    memcpy(dacc[j], dacc[i], 3 * sizeof(double));
  }
  memcpy(facc[j], facc[i], NF * sizeof(double));
  if (blend > 0) memcpy(fjump[j], fjump[i], 3 * sizeof(double));
  wvol[j] = wvol[i];
  r0[j] = r0[i];
  ownid[j] = ownid[i];
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::set_arrays(int i)
{
  npartner[i] = 0;
  for (int k = 0; k < NF; k++) facc[i][k] = (k % 4 == 0) ? 1.0 : 0.0;
  wvol[i] = 0.0;
  if (blend > 0) fjump[i][0] = fjump[i][1] = fjump[i][2] = 0.0;
  if (store_shape) dacc[i][0] = dacc[i][1] = dacc[i][2] = 0.0;
  r0[i] = -1.0;    // taken from the radius at the first build
  ownid[i] = 0;
}

/* ---------------------------------------------------------------------- */

int FixGSPHReference::peratom_fixed() const
{
  return NF + 3 * store_shape + 3 * (blend > 0);
}

/* ---------------------------------------------------------------------- */

int FixGSPHReference::pack_rows(int i, double *buf)
{
  int m = 0;
  const int np = npartner[i];
  buf[m++] = ubuf(np).d;
  for (int k = 0; k < np; k++) buf[m++] = ubuf(partner[i][k]).d;
  for (int k = 0; k < 3 * np; k++) buf[m++] = bgrad[i][k];
  if (store_shape) {
    for (int k = 0; k < np; k++) buf[m++] = nshape[i][k];
    for (int k = 0; k < 3; k++) buf[m++] = dacc[i][k];
  }
  for (int k = 0; k < NF; k++) buf[m++] = facc[i][k];
  if (blend > 0)
    for (int k = 0; k < 3; k++) buf[m++] = fjump[i][k];
  buf[m++] = wvol[i];
  buf[m++] = r0[i];
  return m;
}

int FixGSPHReference::pack_exchange(int i, double *buf)
{
  // the own ID travels with the rows between ranks; a restart file keeps IDs, so it is not
  // written there (which leaves the file format as it was)
  const int m = pack_rows(i, buf);
  buf[m] = ubuf(ownid[i]).d;
  return m + 1;
}

/* ---------------------------------------------------------------------- */

int FixGSPHReference::unpack_exchange(int nlocal, double *buf)
{
  const int m = unpack_rows(nlocal, buf);
  ownid[nlocal] = static_cast<tagint>(ubuf(buf[m]).i);
  return m + 1;
}

int FixGSPHReference::unpack_rows(int nlocal, double *buf)
{
  int m = 0;
  const int np = static_cast<int>(ubuf(buf[m++]).i);
  if (np > maxpartner) grow_partners(np);
  npartner[nlocal] = np;
  for (int k = 0; k < np; k++) partner[nlocal][k] = static_cast<tagint>(ubuf(buf[m++]).i);
  for (int k = 0; k < 3 * np; k++) bgrad[nlocal][k] = buf[m++];
  if (store_shape) {
    for (int k = 0; k < np; k++) nshape[nlocal][k] = buf[m++];
    for (int k = 0; k < 3; k++) dacc[nlocal][k] = buf[m++];
  }
  for (int k = 0; k < NF; k++) facc[nlocal][k] = buf[m++];
  if (blend > 0)
    for (int k = 0; k < 3; k++) fjump[nlocal][k] = buf[m++];
  wvol[nlocal] = buf[m++];
  r0[nlocal] = buf[m++];
  return m;
}

/* ---------------------------------------------------------------------- */

int FixGSPHReference::pack_restart(int i, double *buf)
{
  const int n = pack_rows(i, &buf[1]);
  buf[0] = n + 1;
  return n + 1;
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  unpack_rows(nlocal, &extra[nlocal][m + 1]);
  ownid[nlocal] = atom->tag[nlocal];
}

/* ---------------------------------------------------------------------- */

int FixGSPHReference::size_restart(int i)
{
  return 4 + (4 + store_shape) * npartner[i] + peratom_fixed();
}

/* ---------------------------------------------------------------------- */

int FixGSPHReference::maxsize_restart()
{
  return 4 + (4 + store_shape) * maxpartner + peratom_fixed();
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::write_restart(FILE *fp)
{
  if (comm->me == 0) {
    double buf[6] = {static_cast<double>(built),        static_cast<double>(last_reset),
                     static_cast<double>(maxpartner),   static_cast<double>(nresets),
                     static_cast<double>(kernel_style), static_cast<double>(blend_start)};
    int size = 6 * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(buf, sizeof(double), 6, fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::restart(char *buf)
{
  auto *list_ = reinterpret_cast<double *>(buf);
  built = static_cast<int>(list_[0]);
  last_reset = static_cast<bigint>(list_[1]);
  const int mp = static_cast<int>(list_[2]);
  nresets = static_cast<bigint>(list_[3]);
  if (static_cast<int>(list_[4]) != kernel_style)
    error->all(FLERR, "Fix gsph/reference: restart was written with a different kernel");
  if (mp > maxpartner) grow_partners(mp);
  blend_start = static_cast<bigint>(list_[5]);
}

/* ---------------------------------------------------------------------- */

int FixGSPHReference::pack_forward_comm(int n, int *list_, double *buf, int, int *)
{
  const double *vfrac = atom->vfrac, *radius = atom->radius;
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list_[k];
    buf[m++] = vfrac[j];
    buf[m++] = radius[j];
    for (int c = 0; c < NF; c++) buf[m++] = facc[j][c];
  }
  return m;
}

/* ---------------------------------------------------------------------- */

void FixGSPHReference::unpack_forward_comm(int n, int first, double *buf)
{
  double *vfrac = atom->vfrac, *radius = atom->radius;
  int m = 0;
  for (int k = first; k < first + n; k++) {
    vfrac[k] = buf[m++];
    radius[k] = buf[m++];
    for (int c = 0; c < NF; c++) facc[k][c] = buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

double FixGSPHReference::compute_vector(int n)
{
  if (n == 0) return static_cast<double>(nresets);
  if (n == 1) return reset_time;
  if (n == 2) return static_cast<double>(maxpartner_seen);
  if (n == 3) return maxdev;
  if (n == 4) return static_cast<double>(nfallback);
  if (n == 5) return cell_ratio;
  return static_cast<double>(nlinear);
}

/* ---------------------------------------------------------------------- */

double FixGSPHReference::memory_usage()
{
  const double nmax = atom->nmax;
  // npartner, ownid; partner, pindex, bgrad (and nshape) rows; facc, wvol, r0, fjump, dacc
  return nmax *
      (sizeof(int) + sizeof(tagint) +
       maxpartner * (sizeof(tagint) + sizeof(int) + (3 + store_shape) * sizeof(double)) +
       (NF + 2 + 3 * (blend > 0) + 3 * store_shape) * sizeof(double));
}
