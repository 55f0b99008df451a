/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#include "fix_gsph_wall.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_gsph_reference.h"
#include "modify.h"
#include "update.h"

#include "gsph_args.h"
#include "gsph_tensor.h"

#include <cmath>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ----------------------------------------------------------------------
   fix ID group gsph/wall x|y|z lo|hi position [vel V] [slip|stick] [hold face|centre]
       [arrive field K]
------------------------------------------------------------------------- */

FixGSPHWall::FixGSPHWall(LAMMPS *lmp, int narg, char **arg) :
    FixGSPHRows(lmp, narg, arg), dir(2), side(1), stick(0), pos(0.0), vel(0.0), force_flag(0)
{
  if (narg < 6) utils::missing_cmd_args(FLERR, "fix gsph/wall", error);
  if (!atom->smd_data_9_flag || !atom->rho_flag)
    error->all(FLERR, "Fix gsph/wall requires atom_style gsph");
  dir = GSPH::choice(error, "Fix gsph/wall", 3, "direction", arg[3], {"x", "y", "z"});
  side = GSPH::choice(error, "Fix gsph/wall", 4, "side", arg[4], {"lo", "hi"}) == 0 ? 1 : -1;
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
      hold_centre = GSPH::choice(error, "Fix gsph/wall", iarg + 1, "hold", arg[iarg + 1],
                                 {"face", "centre"}) == 1;
      iarg += 2;
    } else if (strcmp(arg[iarg], "arrive") == 0) {
      if (iarg + 3 > narg) utils::missing_cmd_args(FLERR, "fix gsph/wall arrive", error);
      GSPH::choice(error, "Fix gsph/wall", iarg + 1, "arrive", arg[iarg + 1], {"field"});
      kfield = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (!(kfield > 0.0))
        error->all(FLERR, iarg + 2, "Fix gsph/wall: arrive field stiffness must be > 0");
      iarg += 3;
    } else if (strcmp(arg[iarg], "slip") == 0) {
      stick = 0;
      iarg++;
    } else {
      error->all(FLERR, iarg, "Unknown fix gsph/wall keyword: {}", arg[iarg]);
    }
  }
  if (dir == 2 && domain->dimension == 2)
    error->all(FLERR, "Fix gsph/wall: no z wall in a 2d simulation");
  if (kfield > 0.0 && !(stick && hold_centre))
    error->all(FLERR, "Fix gsph/wall: arrive field needs stick and hold centre");
  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  for (int k = 0; k < 3; k++) fwall[k] = fwall_all[k] = fimp[k] = 0.0;

  // stick: the captured flag per atom, and with arrive field where it is held (FixGSPHRows)
  if (stick) {
    comm_reverse = kfield > 0.0 ? 3 : 0;
    keep_rows(kfield > 0.0 ? 7 : 1);
  }
}

/* ---------------------------------------------------------------------- */

int FixGSPHWall::setmask()
{
  return POST_INTEGRATE | POST_FORCE;
}

/* ---------------------------------------------------------------------- */

void FixGSPHWall::init()
{
  // the wall moves and holds particles per time step, which a minimization does not have
  if (update->whichflag == 2)
    error->all(FLERR,
               "Fix gsph/wall does not support minimize: hold particles with fix setforce "
               "(and place them with displace_atoms) instead");
  ref = nullptr;
  if (kfield > 0.0) {
    auto fixes = modify->get_fix_by_style("^gsph/reference");
    if (fixes.empty()) error->all(FLERR, "Fix gsph/wall arrive field needs fix gsph/reference");
    ref = dynamic_cast<FixGSPHReference *>(fixes[0]);
  }
}

/* ---------------------------------------------------------------------- */

void FixGSPHWall::setup(int vflag)
{
  post_force(vflag);
  started = true;
}

/* ---------------------------------------------------------------------- */

bool FixGSPHWall::on_wall(int i) const
{
  if (stick) return captured(i) > 0.0 && captured(i) < 3.0;    // the field holds no centre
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
  return hold_centre ? 0.0 : face_offset(i);
}

/* ----------------------------------------------------------------------
   half the extent of the particle's deformed initial cell along the wall normal
------------------------------------------------------------------------- */

double FixGSPHWall::face_offset(int i) const
{
  const double *F = atom->smd_data_9[i];
  const double J = GSPH::det3(F);
  const double v0 = (J > 0.0 && atom->rho[i] > 0.0) ? atom->rmass[i] / (atom->rho[i] * J)
                                                    : atom->vfrac[i];
  const double s0 = std::pow(v0, 1.0 / domain->dimension);
  double Fa = 0.0;
  for (int k = 0; k < domain->dimension; k++) Fa += fabs(F[3 * dir + k]);
  return 0.5 * s0 * Fa;
}

/* ----------------------------------------------------------------------
   arrive field: the material point at the face of particle i's cell, below its centre, sticks
   where the field puts it now (on the plane); its offset from the particle in the initial
   configuration is F^-1 (x_f - x_i)
------------------------------------------------------------------------- */

void FixGSPHWall::capture_on_field(int i)
{
  double *h = fieldhold(i);
  double dc[3] = {0.0, 0.0, 0.0};
  dc[dir] = -side * face_offset(i);
  double Finv[9];
  GSPH::inv3(atom->smd_data_9[i], Finv);
  for (int a = 0; a < 3; a++)
    h[3 + a] = Finv[3 * a] * dc[0] + Finv[3 * a + 1] * dc[1] + Finv[3 * a + 2] * dc[2];
  // the stuck point is where the field puts X_f at the next force evaluation (after the
  // ghosts' kernel metrics are current): pending until then
  h[0] = h[1] = h[2] = std::numeric_limits<double>::quiet_NaN();
  captured(i) = 3.0;
}

/* ----------------------------------------------------------------------
   arrive field: the energy K |x_h(X_f) - x_s|^2 / 2 of each particle held on the field, x_h
   the linear MLS field of its partners at its material point X_f and x_s the stuck point
   (moving with the wall); the partners' forces -K N_J(X_f) r, ghosts' by reverse comm
------------------------------------------------------------------------- */

void FixGSPHWall::field_penalties()
{
  double **f = atom->f;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  // the partners' kernel metrics are only current on ghosts right after a build
  if (ref->metric_supports()) comm->forward_comm(ref);
  fpen.assign(3 * static_cast<size_t>(nall), 0.0);
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || captured(i) != 3.0) continue;
    double d[3], r[3];
    field_point(i, d);
    if (!ref->field_shape(i, d, Nf))
      error->one(FLERR, "Fix gsph/wall arrive field: singular MLS fit at the face of atom {}",
                 atom->tag[i]);
    ref->field_value(i, Nf, r);
    const int np = ref->partners_of(i);
    const int *idx = ref->pindex_of(i);
    double *h = fieldhold(i);
    if (std::isnan(h[0]))    // just caught: it sticks where the field has it, on the plane
      for (int a = 0; a < 3; a++) h[a] = r[a];
    for (int a = 0; a < 3; a++) r[a] -= (a == dir) ? pos : h[a];
    if (domain->dimension == 2) r[2] = 0.0;
    for (int k = 0; k < np; k++)
      for (int a = 0; a < 3; a++) fpen[3 * idx[k] + a] -= kfield * Nf[k] * r[a];
    for (int a = 0; a < 3; a++) fwall[a] += kfield * r[a];
  }
  comm->reverse_comm(this);
  for (int j = 0; j < nlocal; j++)
    for (int a = 0; a < 3; a++) f[j][a] += fpen[3 * j + a];
}

int FixGSPHWall::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int a = 0; a < 3; a++) buf[m++] = fpen[3 * i + a];
  return m;
}

void FixGSPHWall::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int k = 0; k < n; k++)
    for (int a = 0; a < 3; a++) fpen[3 * list[k] + a] += buf[m++];
}

// X_f - X_i in the reference configuration: F_acc times its initial offset
void FixGSPHWall::field_point(int i, double *d) const
{
  const double *Fa = ref->facc_of(i), *h = fieldhold(i);
  for (int a = 0; a < 3; a++) d[a] = Fa[3 * a] * h[3] + Fa[3 * a + 1] * h[4] + Fa[3 * a + 2] * h[5];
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
    if (kfield > 0.0 && captured(i) == 0.0 && side * (x[i][dir] - pos) <= face_offset(i))
      capture_on_field(i);
    if (kfield > 0.0 && captured(i) == 3.0) {
      // a centre held on the field only cannot pass the plane
      if (side * (x[i][dir] - pos) < 0.0) {
        x[i][dir] = pos;
        if (side * (v[i][dir] - vel) < 0.0) v[i][dir] = vel;
      }
      continue;
    }
    const double off = offset(i);
    // held particles are placed before the force evaluation (with the last one's F), so the
    // forces belong to the positions the step ends with and a restart continues exactly
    if (stick && captured(i) == 1.0) {
      x[i][dir] = pos + side * off;
      continue;
    }
    if (side * (x[i][dir] - pos) <= off) {
      const double vold[3] = {v[i][0], v[i][1], v[i][2]};
      x[i][dir] = pos + side * off;
      if (side * (v[i][dir] - vel) < 0.0) v[i][dir] = vel;    // perfectly inelastic arrival
      if (stick) {
        captured(i) = 1.0;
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
  // first the penalties of the particles held on the field, whose partners may be held
  // whole (their forces then go to the wall below)
  if (kfield > 0.0) field_penalties();
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double off = offset(i);
    if (stick) {
      // arrive field: only the first setup holds particles whole (the end rows). The first
      // setup also takes over what a wall defined before this one held here: those were
      // placed with the offset of the F before the last one, so they may sit a little beyond
      // the current offset (1 % covers a step's strain of the impact face of a Taylor bar)
      const bool fresh = captured(i) == 0.0;
      const double reach = started ? off : 1.01 * off;
      if (fresh && side * (x[i][dir] - pos) <= reach && (kfield == 0.0 || !started))
        captured(i) = 1.0;
      if (captured(i) == 0.0 || captured(i) == 3.0) continue;
      for (int k = 0; k < 3; k++) {
        fwall[k] += f[i][k];
        f[i][k] = 0.0;
        v[i][k] = (k == dir) ? vel : 0.0;
      }
      // only a particle caught here is placed now; the others were before the forces
      if (fresh) x[i][dir] = pos + side * off;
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
  if (n == 4) {    // particles held on the field (arrive field)
    double c = 0.0, all = 0.0;
    for (int i = 0; stick && i < atom->nlocal; i++) c += (captured(i) == 3.0) ? 1.0 : 0.0;
    MPI_Allreduce(&c, &all, 1, MPI_DOUBLE, MPI_SUM, world);
    return all;
  }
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
