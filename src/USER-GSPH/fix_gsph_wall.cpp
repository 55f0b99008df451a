/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#include "fix_gsph_wall.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "memory.h"
#include "update.h"

#include "gsph_tensor.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ----------------------------------------------------------------------
   fix ID group gsph/wall x|y|z lo|hi position [vel V] [slip|stick]
------------------------------------------------------------------------- */

FixGSPHWall::FixGSPHWall(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), dir(2), side(1), stick(0), pos(0.0), vel(0.0), force_flag(0),
    captured(nullptr)
{
  if (narg < 6) utils::missing_cmd_args(FLERR, "fix gsph/wall", error);
  if (!atom->smd_data_9_flag || !atom->rho_flag)
    error->all(FLERR, "Fix gsph/wall requires atom_style gsph");
  if (strcmp(arg[3], "x") == 0)
    dir = 0;
  else if (strcmp(arg[3], "y") == 0)
    dir = 1;
  else if (strcmp(arg[3], "z") == 0)
    dir = 2;
  else
    error->all(FLERR, 3, "Fix gsph/wall: direction must be x, y or z, not {}", arg[3]);
  if (strcmp(arg[4], "lo") == 0)
    side = 1;
  else if (strcmp(arg[4], "hi") == 0)
    side = -1;
  else
    error->all(FLERR, 4, "Fix gsph/wall: side must be lo or hi, not {}", arg[4]);
  pos = utils::numeric(FLERR, arg[5], false, lmp);
  int iarg = 6;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "vel") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "fix gsph/wall vel", error);
      vel = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (strcmp(arg[iarg], "stick") == 0) {
      stick = 1;
      iarg++;
    } else if (strcmp(arg[iarg], "hold") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "fix gsph/wall hold", error);
      if (strcmp(arg[iarg + 1], "centre") == 0)
        hold_centre = true;
      else if (strcmp(arg[iarg + 1], "face") == 0)
        hold_centre = false;
      else
        error->all(FLERR, iarg + 1, "Fix gsph/wall: hold must be centre or face, not {}",
                   arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "slip") == 0) {
      stick = 0;
      iarg++;
    } else {
      error->all(FLERR, iarg, "Unknown fix gsph/wall keyword: {}", arg[iarg]);
    }
  }
  if (dir == 2 && domain->dimension == 2)
    error->all(FLERR, "Fix gsph/wall: no z wall in a 2d simulation");
  vector_flag = 1;
  size_vector = 4;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  for (int k = 0; k < 3; k++) fwall[k] = fwall_all[k] = fimp[k] = 0.0;

  if (stick) {
    restart_peratom = 1;
    maxexchange = 1;
    FixGSPHWall::grow_arrays(atom->nmax);
    atom->add_callback(Atom::GROW);
    atom->add_callback(Atom::RESTART);
    for (int i = 0; i < atom->nlocal; i++) captured[i] = 0.0;
  }
}

/* ---------------------------------------------------------------------- */

FixGSPHWall::~FixGSPHWall()
{
  if (copymode) return;
  if (stick) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(captured);
}

/* ---------------------------------------------------------------------- */

int FixGSPHWall::setmask()
{
  return POST_INTEGRATE | POST_FORCE;
}

/* ---------------------------------------------------------------------- */

void FixGSPHWall::init() {}

/* ---------------------------------------------------------------------- */

void FixGSPHWall::setup(int vflag)
{
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

bool FixGSPHWall::on_wall(int i) const
{
  if (stick) return captured[i] > 0.0;
  return side * (atom->x[i][dir] - pos) <= offset(i);
}

/* ---------------------------------------------------------------------- */

bool FixGSPHWall::body_plane(double n[3], double &c) const
{
  if (!hold_centre) return false;
  n[0] = n[1] = n[2] = 0.0;
  n[dir] = -side;    // the body lies where side (x - pos) >= 0
  c = -side * pos;
  return true;
}

/* ----------------------------------------------------------------------
   a particle is a cell, not a point: its face towards the wall lies half the extent of its
   deformed initial cell (F times a cube of the initial spacing) from its centre, so the wall
   holds the centre that far off the plane. Holding centres on the plane would leave the outer
   half-cells outside the body and crush the wall layer through the MLS extrapolation.
------------------------------------------------------------------------- */

double FixGSPHWall::offset(int i) const
{
  if (hold_centre) return 0.0;
  const double *F = atom->smd_data_9[i];
  const double Fa = fabs(F[3 * dir]) + fabs(F[3 * dir + 1]) + fabs(F[3 * dir + 2]);
  const double J = GSPH::det3(F);
  // initial volume from the reference volume and the deformation up to now
  const double v0 = (J > 0.0 && atom->rho[i] > 0.0) ? atom->rmass[i] / (atom->rho[i] * J)
                                                    : atom->vfrac[i];
  const double s0 = std::pow(v0, 1.0 / domain->dimension);
  return 0.5 * s0 *
      (domain->dimension == 2 && dir < 2 ? fabs(F[3 * dir]) + fabs(F[3 * dir + 1]) : Fa);
}

/* ----------------------------------------------------------------------
   move the wall with the particles' drift, then put particles that crossed it back on it
------------------------------------------------------------------------- */

void FixGSPHWall::post_integrate()
{
  pos += vel * update->dt;
  double **x = atom->x, **v = atom->v;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double off = offset(i);
    if (side * (x[i][dir] - pos) <= off) {
      const double vold[3] = {v[i][0], v[i][1], v[i][2]};
      x[i][dir] = pos + side * off;
      if (side * (v[i][dir] - vel) < 0.0) v[i][dir] = vel;    // perfectly inelastic arrival
      if (stick) {
        captured[i] = 1.0;
        for (int k = 0; k < 3; k++)
          if (k != dir) v[i][k] = 0.0;
      }
      // the wall's impulse on the particle, m dv, is part of the force on the wall
      const double mdt = atom->rmass[i] / update->dt;
      for (int k = 0; k < 3; k++) fimp[k] -= mdt * (v[i][k] - vold[k]);
    }
  }
}

/* ----------------------------------------------------------------------
   cancel the force component(s) that would move a held particle off the wall's motion
------------------------------------------------------------------------- */

void FixGSPHWall::post_force(int)
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const int *mask = atom->mask;
  force_flag = 0;
  for (int k = 0; k < 3; k++) {
    fwall[k] = fimp[k];
    fimp[k] = 0.0;
  }
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double off = offset(i);
    if (stick) {
      if (side * (x[i][dir] - pos) <= off) captured[i] = 1.0;
      if (captured[i] == 0.0) continue;
      for (int k = 0; k < 3; k++) {
        fwall[k] += f[i][k];
        f[i][k] = 0.0;
        v[i][k] = (k == dir) ? vel : 0.0;
      }
      x[i][dir] = pos + side * off;
    } else {
      if (side * (x[i][dir] - pos) > off) continue;
      // unilateral: hold only while pushed against the wall
      if (side * f[i][dir] > 0.0) continue;
      fwall[dir] += f[i][dir];
      f[i][dir] = 0.0;
      v[i][dir] = vel;
    }
  }
}

/* ---------------------------------------------------------------------- */

double FixGSPHWall::compute_vector(int n)
{
  if (n == 3) return pos;
  if (force_flag == 0) {
    MPI_Allreduce(fwall, fwall_all, 3, MPI_DOUBLE, MPI_SUM, world);
    force_flag = 1;
  }
  return fwall_all[n];
}

/* ---------------------------------------------------------------------- */

void FixGSPHWall::write_restart(FILE *fp)
{
  if (comm->me == 0) {
    int size = sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&pos, sizeof(double), 1, fp);
  }
}

void FixGSPHWall::restart(char *buf)
{
  pos = reinterpret_cast<double *>(buf)[0];
}

/* ---------------------------------------------------------------------- */

void FixGSPHWall::grow_arrays(int nmax)
{
  memory->grow(captured, nmax, "gsph/wall:captured");
}

void FixGSPHWall::copy_arrays(int i, int j, int)
{
  captured[j] = captured[i];
}

void FixGSPHWall::set_arrays(int i)
{
  captured[i] = 0.0;
}

int FixGSPHWall::pack_exchange(int i, double *buf)
{
  buf[0] = captured[i];
  return 1;
}

int FixGSPHWall::unpack_exchange(int nlocal, double *buf)
{
  captured[nlocal] = buf[0];
  return 1;
}

int FixGSPHWall::pack_restart(int i, double *buf)
{
  buf[0] = 2;
  buf[1] = captured[i];
  return 2;
}

void FixGSPHWall::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  captured[nlocal] = extra[nlocal][m + 1];
}

int FixGSPHWall::size_restart(int)
{
  return 2;
}

int FixGSPHWall::maxsize_restart()
{
  return 2;
}

double FixGSPHWall::memory_usage()
{
  return stick ? atom->nmax * sizeof(double) : 0.0;
}
