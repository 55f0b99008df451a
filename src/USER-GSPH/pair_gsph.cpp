/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#include "pair_gsph.h"

#include "atom.h"
#include "citeme.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_gsph_integrate.h"
#include "fix_gsph_material.h"
#include "fix_gsph_reference.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"

#include "gsph_args.h"
#include "gsph_kernel.h"
#include "gsph_material.h"
#include "gsph_partners.h"
#include "gsph_tensor.h"
#include "gsph_version.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

static constexpr int NF = 9;
static constexpr double BIG = 1.0e300;

// a particle's size V^(1/dim) from its volume (area in 2d)
static inline double particle_size(int dim, double v)
{
  return dim == 3 ? std::cbrt(v) : std::sqrt(v);
}

using GSPH::det3;
using GSPH::mul3;

/* ---------------------------------------------------------------------- */

PairGSPH::PairGSPH(LAMMPS *lmp) :
    Pair(lmp), cutfactor(2.0), stab(0.0), visc_q1(0.0), visc_q2(0.0), cut_global(0.0), rmax(0.0),
    visc(false), wcell(true), ref(nullptr), dt_stable(0.0), eng_stab(0.0), stab_smallest(false)
{
  if (lmp->citeme) lmp->citeme->add(GSPH::cite_gsph);
  single_enable = 0;
  restartinfo = 1;
  one_coeff = 1;
  manybody_flag = 1;
  no_virial_fdotr_compute = 0;
}

/* ---------------------------------------------------------------------- */

PairGSPH::~PairGSPH()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

/* ---------------------------------------------------------------------- */

void PairGSPH::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  const double *xx = atom->x[0];
  const double *vv = visc ? force_velocities() : nullptr;
  double *ff = atom->f[0];
  double **defgrad = atom->smd_data_9;
  double **stress = atom->smd_stress;
  double *vfrac = atom->vfrac;
  double *rmass = atom->rmass;
  double *rho = atom->rho;
  double *epsp = atom->eff_plastic_strain;
  double *epsp_rate = atom->eff_plastic_strain_rate;
  double *temperature = atom->temperature;
  const int nlocal = atom->nlocal;
  const int dim = domain->dimension;
  const double dt = update->dt;

  const int *npartner = ref->npartner;
  int **pindex = ref->pindex;
  double **bgrad = ref->bgrad;
  double **facc = ref->facc;
  const double *wvol = ref->wvol;

  double dtmin = BIG, maxdev = 0.0;
  const bool need_dt = want_dt || want_dt_once;
  const bool setup_replay = commit && update->setupflag;

  const bool stab_on = stab > 0.0;
  for (int i = 0; i < nlocal; i++) {
    // The partner rows of atom i + 1 are fetched while atom i is computed: a row ends a few
    // cache lines into its (maxpartner-wide) allocation, so the hardware prefetcher never
    // locks on, and the gather stalled on every row's first lines (~40% of a Taylor bar step).
    if (i + 1 < nlocal) prefetch_rows(i + 1, npartner[i + 1], stab_on);
    const int np = npartner[i];
    if (np == 0) continue;
    FixGSPHMaterial *mat = material_of(i);
    if (!mat) error->one(FLERR, "Pair gsph: atom {} belongs to no fix gsph/material", atom->tag[i]);

    double Fr[NF], Ft[NF], Fd[NF], dn[3] = {0.0, 0.0, 0.0}, sig[6], psi = 0.0;
    const double *nsh = stab_on ? ref->nshape[i] : nullptr;
    GSPH::gather_any(dim, visc, stab_on, i, np, pindex[i], bgrad[i], nsh, xx, vv, Fr, Fd, dn);
    mul3(Fr, facc[i], Ft);
    // A run's setup evaluates the positions the last step left, whose state the particle
    // already holds: running the model again would advance it by a step of no duration (a
    // rate-dependent yield stress then sees no rate and flows). The forces then take the
    // stored stress, and the energy the one that step left (models with history keep it; on
    // copies, the model would relax a rate-dependent overstress and report less), else the
    // model's value on copies. Without commit, copies as well.
    const bool replay = setup_replay && same_F(Ft, defgrad[i]);
    const bool keep = commit && !replay;
    double *hist = mat->history(i);
    double *elast = mat->last_energy(i);
    double ep = epsp[i], epr = epsp_rate[i], temp = temperature[i];
    int bad = -1;
    if (replay && elast && std::isfinite(*elast)) {
      psi = *elast;
    } else {
      if (!keep && hist) {
        const int nh = mat->nhistory();
        if (static_cast<int>(hist_dry.size()) < nh) hist_dry.resize(nh);
        std::copy(hist, hist + nh, hist_dry.begin());
        hist = hist_dry.data();
      }
      bad = mat->model->update(1, reinterpret_cast<const double(*)[9]>(Ft),
                               reinterpret_cast<const double(*)[9]>(defgrad[i]), dt, hist, &ep,
                               &epr, mat->heat ? &temp : nullptr,
                               reinterpret_cast<double(*)[6]>(sig), &psi, nullptr);
    }
    const double Jr = det3(Fr);
    if (bad >= 0 || !(Jr > 0.0))
      error->one(FLERR,
                 "Pair gsph: atom {} has det(F) = {} (relative {}): the particle is inverted",
                 atom->tag[i], det3(Ft), Jr);
    if (replay)
      for (int k = 0; k < 6; k++) sig[k] = stress[i][k];
    if (keep) {
      epsp[i] = ep;
      epsp_rate[i] = epr;
      temperature[i] = temp;
      for (int k = 0; k < NF; k++) defgrad[i][k] = Ft[k];
      for (int k = 0; k < 6; k++) stress[i][k] = sig[k];
      if (elast) *elast = psi;
    }

    // first Piola-Kirchhoff stress w.r.t. the current reference: P = Jr sigma Fr^-T
    double Ci[NF];    // Fr^-T, row-major
    GSPH::cof3(Fr, Jr, Ci);
    double S[NF] = {sig[0], sig[3], sig[4], sig[3], sig[1], sig[5], sig[4], sig[5], sig[2]};
    if (visc) {
      // bulk artificial viscosity (opt-in): q = rho l (q1 c |tr D| + q2 l (tr D)^2) in
      // compression, with tr D = tr(dF_rel/dt F_rel^-1) from the same smoothed gradients
      // tr(Fd Fr^-1) = sum_ab Fd_ab (Fr^-1)_ba = sum_ab Fd_ab Ci_ab  (Ci = Fr^-T)
      double trD = 0.0;
      for (int k = 0; k < NF; k++) trD += Fd[k] * Ci[k];
      if (trD < 0.0) {
        const double rhoc = rmass[i] / (Jr * vfrac[i]);
        const double l = particle_size(dim, Jr * vfrac[i]);
        const double q = rhoc * l * (visc_q1 * mat->c0 * (-trD) + visc_q2 * l * trD * trD);
        S[0] -= q;
        S[4] -= q;
        S[8] -= q;
      }
    }
    double P[NF];
    mul3(S, Ci, P);
    // quadrature weight: the reference cell (integration constraint exact) or the particle's
    // own volume m/rho_ref (mass-consistent, conservative across resets; see the doc page)
    const double w = wcell ? wvol[i] : vfrac[i];
    const double wJ = w * Jr;
    for (int k = 0; k < NF; k++) P[k] *= wJ;

    const double v0 = vfrac[i] / det3(facc[i]);    // initial volume
    double kk = 0.0, d[3] = {0.0, 0.0, 0.0};
    if (stab_on) {
      // d_I = x_I - sum_J N_J(X_I) x_J + d_acc (see the stabilization note below)
      const double *da = ref->dacc[i];
      for (int a = 0; a < 3; a++) d[a] = da[a] - dn[a];
      // length of the penalty: sqrt(V) (volume), or the smallest spacing sigma_min(F_acc) l0
      // (smallest), so that rows squeezed together keep the restoring force a column needs
      auto area = [dim](double v) {    // V^(2/d)
        if (dim == 2) return v;
        const double l = std::cbrt(v);
        return l * l;
      };
      const double l2 = stab_smallest
          ? std::min(GSPH::smallest_stretch2(dim, facc[i]), 1.0) * area(v0)
          : area(vfrac[i]);
      kk = stab * mat->modulus * w / l2;
      for (int a = 0; a < dim; a++) ff[3 * i + a] -= kk * d[a];
      const double es = 0.5 * kk * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (eflag_global) eng_stab += es;
      if (eflag_atom) eatom[i] += es;
    }
    GSPH::scatter_any(dim, stab_on, np, pindex[i], bgrad[i], nsh, ff, P, kk, d);
    if (vflag_atom) virial_atom(i, dim, wJ, S, kk, dn, d);

    // bookkeeping: density, energies, stable step, distortion since the reset
    if (!commit) continue;
    const double vcur = Jr * vfrac[i];
    rho[i] = rmass[i] / vcur;
    if (eflag) {
      const double e = psi * v0;
      if (eflag_global) eng_vdwl += e;
      if (eflag_atom) eatom[i] += e;
    }
    if (need_dt) dtmin = MIN(dtmin, particle_size(dim, vcur) / mat->c0);
    double dev = 0.0;
    for (int k = 0; k < NF; k++) dev = MAX(dev, fabs(Fr[k] - ((k % 4 == 0) ? 1.0 : 0.0)));
    maxdev = MAX(maxdev, dev);
  }

  if (eflag_global) eng_vdwl += eng_stab;
  eng_stab = 0.0;
  if (contact > 0.0) contact_forces();
  if (!commit) return;
  dt_stable = dtmin;
  want_dt_once = false;
  if (ref->adaptive > 0.0)
    MPI_Allreduce(&maxdev, &ref->maxdev, 1, MPI_DOUBLE, MPI_MAX, world);
  else
    ref->maxdev = maxdev;

  if (vflag_fdotr) virial_fdotr_compute();
}

/* ----------------------------------------------------------------------
   per-atom virial (compute stress/atom) of the forces atom i's stress and stabilization put
   on its partners, sum_J x_J (x) f_J: the stress part is -w J_r S (its gradients are linearly
   consistent: sum_J B_IJ = 0, sum_J (x_J - x_I) (x) B_IJ = F_rel), the stabilization part
   k dn (x) d (its forces sum to zero, dn = sum_J N_J (x_J - x_I)). Summed over the atoms it is
   the global virial of f dot r, component for component (xy = x f_y as there).
------------------------------------------------------------------------- */

void PairGSPH::virial_atom(int i, int dim, double wJ, const double *S, double kk, const double *dn,
                           const double *d)
{
  double *va = vatom[i];
  va[0] += -wJ * S[0] + kk * dn[0] * d[0];
  va[1] += -wJ * S[4] + kk * dn[1] * d[1];
  va[3] += -wJ * S[1] + kk * dn[0] * d[1];
  if (dim == 2) return;    // no z forces: no zz, xz, yz virial
  va[2] += -wJ * S[8] + kk * dn[2] * d[2];
  va[4] += -wJ * S[2] + kk * dn[0] * d[2];
  va[5] += -wJ * S[5] + kk * dn[1] * d[2];
}

/* ----------------------------------------------------------------------
   the forces of the current reference at the current positions, with the particles' state
   (F, stress, history, density, stable step) left as it was: fix gsph/reference blend
   compares the forces of two references at the same positions
------------------------------------------------------------------------- */

void PairGSPH::compute_forces_only()
{
  commit = false;
  compute(0, 0);
  commit = true;
}

/* ---------------------------------------------------------------------- */

void PairGSPH::prefetch_rows(int i, int np, bool shape) const
{
#if defined(__GNUC__)
  auto fetch = [](const void *row, size_t bytes) {
    constexpr size_t LINE = 64;
    const char *p = static_cast<const char *>(row);
    for (size_t off = 0; off < bytes; off += LINE) __builtin_prefetch(p + off);
  };
  const size_t n = np;
  fetch(ref->bgrad[i], 3 * n * sizeof(double));
  fetch(ref->pindex[i], n * sizeof(int));
  if (shape) fetch(ref->nshape[i], n * sizeof(double));
#else
  (void) i;
  (void) np;
  (void) shape;
#endif
}

/* ----------------------------------------------------------------------
   optional stabilization (opt-in, pair_style gsph stabilize alpha): penalise the distance of
   each particle from the MLS approximant at its reference position,
   d_I = x_I - sum_J N_J(X_I) x_J. Non-interpolating MLS with lumped masses admits nodal
   patterns the approximant does not see (near-zero strain energy, full kinetic energy); d_I
   measures exactly those and vanishes for any affine motion (linear consistency).
   W = alpha/2 sum_I k_I |d_I|^2, k_I = M w_I / V_I^(2/d), M = K + 4/3 G.
------------------------------------------------------------------------- */

/* ---------------------------------------------------------------------- */

void PairGSPH::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
}

/* ----------------------------------------------------------------------
   pair_style gsph [cutfactor c]: ghost cutoff = c * max support radius; the margin over
   the partner search radius covers partners drifting apart between resets
------------------------------------------------------------------------- */

void PairGSPH::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "cutfactor") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style gsph cutfactor", error);
      cutfactor = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (cutfactor <= 1.0)
        error->all(FLERR, iarg + 1, "Pair gsph: cutfactor must be > 1, got {}", cutfactor);
      iarg += 2;
    } else if (strcmp(arg[iarg], "viscosity") == 0) {
      if (iarg + 3 > narg) utils::missing_cmd_args(FLERR, "pair_style gsph viscosity", error);
      visc_q1 = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      visc_q2 = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (visc_q1 < 0.0 || visc_q2 < 0.0)
        error->all(FLERR, iarg + 1, "Pair gsph: viscosity coefficients must be >= 0");
      visc = (visc_q1 > 0.0 || visc_q2 > 0.0);
      iarg += 3;
    } else if (strcmp(arg[iarg], "weight") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style gsph weight", error);
      wcell = GSPH::choice(error, "Pair gsph", iarg + 1, "weight", arg[iarg + 1],
                           {"cell", "volume"}) == 0;
      iarg += 2;
    } else if (strcmp(arg[iarg], "stabilize") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style gsph stabilize", error);
      stab = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (stab < 0.0) error->all(FLERR, iarg + 1, "Pair gsph: stabilize must be >= 0");
      iarg += 2;
    } else if (strcmp(arg[iarg], "contact") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style gsph contact", error);
      contact = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (contact < 0.0)
        error->all(FLERR, iarg + 1, "Pair gsph: contact must be >= 0, got {}", contact);
      iarg += 2;
    } else if (strcmp(arg[iarg], "stabilize/length") == 0) {
      if (iarg + 2 > narg)
        utils::missing_cmd_args(FLERR, "pair_style gsph stabilize/length", error);
      stab_smallest = GSPH::choice(error, "Pair gsph", iarg + 1, "stabilize/length", arg[iarg + 1],
                                   {"volume", "smallest"}) == 1;
      iarg += 2;
    } else {
      error->all(FLERR, iarg, "Unknown pair_style gsph keyword: {}", arg[iarg]);
    }
  }
}

/* ---------------------------------------------------------------------- */

void PairGSPH::coeff(int narg, char **arg)
{
  if (narg != 2) error->all(FLERR, "Pair coeff for gsph takes no parameters: pair_coeff * *");
  if (!allocated) allocate();
  int ilo, ihi, jlo_, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo_, jhi, error);
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo_, i); j <= jhi; j++) setflag[i][j] = 1;
}

/* ---------------------------------------------------------------------- */

void PairGSPH::init_style()
{
  if (atom->get_style() != "gsph")
    error->all(FLERR, "Pair gsph requires atom_style gsph, not {}", atom->get_style());
  if (force->newton_pair == 0) error->all(FLERR, "Pair gsph requires newton pair on");
  // rRESPA calls none of the hooks the reference and the integration live in: nothing would
  // move and the strain energy would stay 0
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Pair gsph does not support run_style respa: use run_style verlet");

  auto refs = modify->get_fix_by_style("^gsph/reference$");
  if (refs.empty())
    error->all(FLERR, "Pair gsph requires fix gsph/reference (the reference configuration)");
  ref = dynamic_cast<FixGSPHReference *>(refs[0]);
  want_dt = want_dt_once = false;    // until a fix asks (fix gsph/integrate)

  materials.clear();
  for (auto *ifix : modify->get_fix_by_style("^gsph/material$"))
    materials.push_back(dynamic_cast<FixGSPHMaterial *>(ifix));
  if (materials.empty()) error->all(FLERR, "Pair gsph requires at least one fix gsph/material");
  if (visc && !comm->ghost_velocity)
    error->all(FLERR, "Pair gsph viscosity needs ghost velocities: use comm_modify vel yes");
  integrators.clear();
  for (auto *f : modify->get_fix_by_style("^gsph/integrate$")) {
    auto *integ = dynamic_cast<FixGSPHIntegrate *>(f);
    if (!integ) continue;
    integ->keep_kicks(visc);
    if (visc) integrators.push_back(integ);
  }
  if (stab > 0.0 && !ref->store_shape)
    error->all(FLERR,
               "Pair gsph stabilize needs the shape values: add 'shape yes' to fix "
               "gsph/reference");

  // every particle with shape data needs exactly one material: fail at setup, not mid-run
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & ref->groupbit)) continue;
    int n = 0;
    for (auto *m : materials)
      if (mask[i] & m->groupbit) n++;
    if (n == 0)
      error->one(FLERR, "Pair gsph: atom {} is in no fix gsph/material group", atom->tag[i]);
    if (n > 1) {
      std::string ids;
      for (auto *m : materials)
        if (mask[i] & m->groupbit) ids += (ids.empty() ? "" : ", ") + std::string(m->id);
      error->one(FLERR,
                 "Pair gsph: atom {} is in the groups of {} fix gsph/material ({}): a particle "
                 "takes one material",
                 atom->tag[i], n, ids);
    }
  }

  // from the initial support radii: a restart sets up the same ghost region
  rmax = ref->max_initial_radius();
  if (rmax <= 0.0) error->all(FLERR, "Pair gsph: all support radii are zero: set the radius");
  cut_global = cutfactor * rmax;
  // No neighbour list of its own: the partners live in fix gsph/reference. But LAMMPS gives
  // the request with the smallest custom cutoff the full pair cutoff + skin instead (see
  // Neighbor::morph_unique): the search list of fix gsph/reference (search radius) and the
  // one of compute gsph/health (about the spacing) would hold 3 to 100 times the atoms they
  // need. This one, never built, takes that place. With binning only (other styles size
  // their bins from the smallest cutoff).
  if (neighbor->style == Neighbor::BIN) {
    auto *req = neighbor->add_request(this, NeighConst::REQ_FULL | NeighConst::REQ_OCCASIONAL);
    req->set_cutoff(1.0e-6 * cut_global);
  }

  // contact between bodies: a perpetual half list of its own, about a particle size (above the
  // request just made, so LAMMPS keeps its cutoff); room for particles that grow by half.
  // (clist stays: a run with the same requests keeps the lists without a new init_list)
  if (contact > 0.0) {
    double smax = 0.0;
    const double *vfrac = atom->vfrac;
    for (int i = 0; i < atom->nlocal; i++)
      if (mask[i] & ref->groupbit) smax = MAX(smax, particle_size(domain->dimension, vfrac[i]));
    MPI_Allreduce(&smax, &cut_contact, 1, MPI_DOUBLE, MPI_MAX, world);
    cut_contact *= 1.5;
    if (cut_contact >= cut_global)
      error->all(FLERR, "Pair gsph contact: particle size {} exceeds the pair cutoff {}",
                 cut_contact / 1.5, cut_global);
    auto *req = neighbor->add_request(this);
    req->set_id(1);
    req->set_cutoff(cut_contact);
  }
}

/* ----------------------------------------------------------------------
   F of the stored state (the last step's) and the one evaluated now agree to round-off
------------------------------------------------------------------------- */

bool PairGSPH::same_F(const double *Fnow, const double *Fstored)
{
  double dmax = 0.0, fmax = 0.0;
  for (int k = 0; k < 9; k++) {
    dmax = MAX(dmax, fabs(Fnow[k] - Fstored[k]));
    fmax = MAX(fmax, fabs(Fnow[k]));
  }
  return dmax <= 1.0e-13 * fmax;
}

/* ----------------------------------------------------------------------
   the velocities the viscous forces see. In a step they are velocity Verlet's half-step ones,
   v_n - dt/2 f_n/m of the step they belong to; a run's setup would see the full-step v_n, and
   a continued or restarted run would go on from other forces than the uninterrupted one. So
   the setup takes v minus each atom's last half kick (0 before the first step).
------------------------------------------------------------------------- */

const double *PairGSPH::force_velocities()
{
  if (!update->setupflag || integrators.empty()) return atom->v[0];
  const int nall = atom->nlocal + atom->nghost;
  const int *mask = atom->mask;
  double **v = atom->v;
  vsetup.resize(3 * static_cast<size_t>(nall));
  for (int i = 0; i < nall; i++)
    for (int k = 0; k < 3; k++) vsetup[3 * i + k] = v[i][k];
  for (auto *integ : integrators) {
    integ->forward_kicks();
    for (int i = 0; i < nall; i++)
      if (mask[i] & integ->groupbit)
        for (int k = 0; k < 3; k++) vsetup[3 * i + k] -= integ->kick(i)[k];
  }
  return vsetup.data();
}

/* ---------------------------------------------------------------------- */

void PairGSPH::init_list(int id, NeighList *ptr)
{
  if (id == 1) clist = ptr;
}

/* ----------------------------------------------------------------------
   the fix gsph/material of local or ghost atom i (null if none)
------------------------------------------------------------------------- */

FixGSPHMaterial *PairGSPH::material_of(int i) const
{
  for (auto *m : materials)
    if (atom->mask[i] & m->groupbit) return m;
  return nullptr;
}

/* ----------------------------------------------------------------------
   contact between bodies (pair_style gsph contact K): frictionless linear penalty between
   particles of different bodies closer than d = (s_I + s_J) / 2, s = V^(1/dim) the
   particle size; f = k (d - r), energy k (d - r)^2 / 2, k = K M s^(dim-2) with M the harmonic
   mean of the two materials' K + 4/3 G (the softer one governs)
------------------------------------------------------------------------- */

void PairGSPH::contact_forces()
{
  if (!clist) return;
  const double *xx = atom->x[0];
  double *ff = atom->f[0];
  const double *vfrac = atom->vfrac;
  const tagint *body = atom->molecule;
  const int *mask = atom->mask;
  const int bit = ref->groupbit;
  const int dim = domain->dimension;
  const int inum = clist->inum;
  for (int ii = 0; ii < inum; ii++) {
    const int i = clist->ilist[ii];
    if (!(mask[i] & bit)) continue;
    const double *xi = xx + 3 * i;
    const double si = particle_size(dim, vfrac[i]);
    const double mi = material_of(i)->modulus;
    const int *jlist = clist->firstneigh[i];
    for (int jj = 0; jj < clist->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (body[j] == body[i] || !(mask[j] & bit)) continue;
      const double *xj = xx + 3 * j;
      const double d0 = xi[0] - xj[0], d1 = xi[1] - xj[1], d2 = dim == 3 ? xi[2] - xj[2] : 0.0;
      const double r2 = d0 * d0 + d1 * d1 + d2 * d2;
      const double sj = particle_size(dim, vfrac[j]);
      const double d = MIN(0.5 * (si + sj), cut_contact);
      if (!(r2 < d * d) || r2 == 0.0) continue;
      const double mj = material_of(j)->modulus;
      const double k = contact * 2.0 * mi * mj / (mi + mj) * (dim == 3 ? 0.5 * (si + sj) : 1.0);
      const double r = std::sqrt(r2), pen = d - r, fpair = k * pen / r;
      double *fi = ff + 3 * i, *fj = ff + 3 * j;
      fi[0] += fpair * d0;
      fi[1] += fpair * d1;
      fi[2] += fpair * d2;
      fj[0] -= fpair * d0;
      fj[1] -= fpair * d1;
      fj[2] -= fpair * d2;
      const double e = 0.5 * k * pen * pen;
      if (eflag_global) eng_vdwl += e;
      if (eflag_atom) {
        eatom[i] += 0.5 * e;
        eatom[j] += 0.5 * e;    // newton pair is on: ghosts' shares are summed back
      }
      if (vflag_atom) {
        // half the pair's virial d (x) fpair d to each (ghosts' halves are summed back)
        const double v[6] = {fpair * d0 * d0, fpair * d1 * d1, fpair * d2 * d2,
                             fpair * d0 * d1, fpair * d0 * d2, fpair * d1 * d2};
        for (int c = 0; c < 6; c++) {
          vatom[i][c] += 0.5 * v[c];
          vatom[j][c] += 0.5 * v[c];
        }
      }
    }
  }
}

/* ---------------------------------------------------------------------- */

double PairGSPH::init_one(int, int)
{
  return cut_global;
}

/* ---------------------------------------------------------------------- */

void PairGSPH::write_restart(FILE *fp)
{
  write_restart_settings(fp);
}

void PairGSPH::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) setflag[i][j] = 1;
}

void PairGSPH::write_restart_settings(FILE *fp)
{
  // all settings, so a restarted run needs no new pair_style command; with contact the last
  // flag carries 2 more and the factor follows (restart files without it read as before)
  const double v[7] = {cutfactor,
                       stab,
                       visc_q1,
                       visc_q2,
                       wcell ? 1.0 : 0.0,
                       (stab_smallest ? 1.0 : 0.0) + (contact > 0.0 ? 2.0 : 0.0),
                       contact};
  fwrite(v, sizeof(double), contact > 0.0 ? 7 : 6, fp);
}

void PairGSPH::read_restart_settings(FILE *fp)
{
  double v[7] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if (comm->me == 0) {
    utils::sfread(FLERR, v, sizeof(double), 6, fp, nullptr, error);
    if (v[5] >= 2.0) utils::sfread(FLERR, v + 6, sizeof(double), 1, fp, nullptr, error);
  }
  MPI_Bcast(v, 7, MPI_DOUBLE, 0, world);
  cutfactor = v[0];
  stab = v[1];
  visc_q1 = v[2];
  visc_q2 = v[3];
  visc = (visc_q1 > 0.0 || visc_q2 > 0.0);
  wcell = v[4] != 0.0;
  stab_smallest = std::fmod(v[5], 2.0) != 0.0;
  contact = v[5] >= 2.0 ? v[6] : 0.0;
}

/* ---------------------------------------------------------------------- */

void *PairGSPH::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "cutfactor") == 0) return &cutfactor;
  if (strcmp(name, "contact") == 0) return &contact;
  return nullptr;
}

/* ---------------------------------------------------------------------- */

double PairGSPH::memory_usage()
{
  return Pair::memory_usage();
}
