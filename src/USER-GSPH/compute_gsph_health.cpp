/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#include "compute_gsph_health.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"

#include <Eigen/Dense>

#include "gsph_tensor.h"

#include <cmath>
#include <vector>

using namespace LAMMPS_NS;

/* ----------------------------------------------------------------------
   compute ID group gsph/health spacing
------------------------------------------------------------------------- */

ComputeGSPHHealth::ComputeGSPHHealth(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), spacing(0.0), list(nullptr), ratio(nullptr), nmax(0), nnmin_local(0.0),
    scanned(-1)
{
  if (narg != 4)
    error->all(FLERR, "Illegal compute gsph/health command: compute ID group gsph/health spacing");
  spacing = utils::numeric(FLERR, arg[3], false, lmp);
  if (spacing <= 0.0) error->all(FLERR, 3, "Compute gsph/health: spacing must be > 0");
  vector_flag = 1;
  size_vector = 5;
  extvector = 0;
  memory->create(vector, size_vector, "gsph/health:vector");
  peratom_flag = 1;
  size_peratom_cols = 0;
}

ComputeGSPHHealth::~ComputeGSPHHealth()
{
  memory->destroy(vector);
  memory->destroy(ratio);
}

/* ---------------------------------------------------------------------- */

void ComputeGSPHHealth::init()
{
  scanned = -1;    // a new run may start on the same step with other positions
  if (!force->pair)
    error->all(FLERR, "Compute gsph/health needs a pair style (for the ghost cutoff)");
  if (2.0 * spacing > force->pair->cutforce)
    error->all(FLERR, "Compute gsph/health: spacing {} exceeds the pair cutoff {}", spacing,
               force->pair->cutforce);
  auto *req = neighbor->add_request(this, NeighConst::REQ_FULL | NeighConst::REQ_OCCASIONAL);
  req->set_cutoff(2.0 * spacing);
}

void ComputeGSPHHealth::init_list(int, NeighList *ptr)
{
  list = ptr;
}

/* ---------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   per-atom clumping ratio nn_i / (sigma_min(F_i) spacing) into ratio (0 outside the group,
   RATIO_CAP for an atom without neighbours within 2 spacings) and the smallest nearest
   neighbour distance of the local atoms (nnmin_local); once per step: the global and the
   per-atom vector asked for on the same step (fix halt and a dump) share it
------------------------------------------------------------------------- */

static constexpr double RATIO_CAP = 1.0e3;

void ComputeGSPHHealth::scan()
{
  if (scanned == update->ntimestep) return;
  scanned = update->ntimestep;
  if (atom->nmax > nmax) {
    memory->destroy(ratio);
    nmax = atom->nmax;
    memory->create(ratio, nmax, "gsph/health:ratio");
    vector_atom = ratio;
  }
  double **x = atom->x;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int dim = domain->dimension;
  for (int i = 0; i < nlocal; i++) ratio[i] = 0.0;

  // expected nearest spacing of the affinely deformed arrangement: sigma_min(F) * spacing
  std::vector<double> smin(nlocal, 1.0);
  if (atom->smd_data_9_flag) {
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      const double *F = atom->smd_data_9[i];
      Eigen::Matrix3d M;
      M << F[0], F[1], F[2], F[3], F[4], F[5], F[6], F[7], F[8];
      if (!M.allFinite()) continue;
      if (dim == 2) {
        Eigen::Matrix2d C = M.topLeftCorner<2, 2>().transpose() * M.topLeftCorner<2, 2>();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
        es.computeDirect(C, Eigen::EigenvaluesOnly);
        smin[i] = std::sqrt(std::max(es.eigenvalues()(0), 0.0));
      } else {
        Eigen::Matrix3d C = M.transpose() * M;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(C, Eigen::EigenvaluesOnly);
        smin[i] = std::sqrt(std::max(es.eigenvalues()(0), 0.0));
      }
    }
  }
  nnmin_local = spacing;
  neighbor->build_one(list);
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    if (!(mask[i] & groupbit)) continue;
    const int *jlist = list->firstneigh[i];
    double nni = 1.0e300;
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!(mask[j] & groupbit)) continue;
      const double dx = x[j][0] - x[i][0], dy = x[j][1] - x[i][1];
      const double dz = dim == 3 ? x[j][2] - x[i][2] : 0.0;
      nni = MIN(nni, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    ratio[i] = RATIO_CAP;
    if (nni < 1.0e300) {
      nnmin_local = MIN(nnmin_local, nni);
      if (smin[i] > 0.0) ratio[i] = MIN(nni / (smin[i] * spacing), RATIO_CAP);
    }
  }
}

/* ---------------------------------------------------------------------- */

void ComputeGSPHHealth::compute_vector()
{
  invoked_vector = update->ntimestep;
  scan();
  double **x = atom->x, **v = atom->v;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  double jlo = 1.0e300, jhi = -1.0e300, nbad = 0.0, nnaff = RATIO_CAP;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    nnaff = MIN(nnaff, ratio[i]);
    bool ok = true;
    for (int k = 0; k < 3; k++) ok = ok && std::isfinite(x[i][k]) && std::isfinite(v[i][k]);
    if (!ok) nbad += 1.0;
    if (atom->smd_data_9_flag) {
      const double *F = atom->smd_data_9[i];
      const double J = GSPH::det3(F);
      if (!std::isfinite(J)) nbad += 1.0;
      jlo = MIN(jlo, J);
      jhi = MAX(jhi, J);
    }
  }
  double loc[4] = {nnmin_local / spacing, jlo, -jhi, nnaff}, all[4];
  MPI_Allreduce(loc, all, 4, MPI_DOUBLE, MPI_MIN, world);
  double bad = 0.0;
  MPI_Allreduce(&nbad, &bad, 1, MPI_DOUBLE, MPI_SUM, world);
  vector[0] = all[0];
  vector[1] = atom->smd_data_9_flag ? all[1] : 1.0;
  vector[2] = atom->smd_data_9_flag ? -all[2] : 1.0;
  vector[3] = bad;
  vector[4] = all[3];
}

/* ---------------------------------------------------------------------- */

void ComputeGSPHHealth::compute_peratom()
{
  invoked_peratom = update->ntimestep;
  scan();
}

/* ---------------------------------------------------------------------- */

double ComputeGSPHHealth::memory_usage()
{
  return static_cast<double>(nmax) * sizeof(double);
}
