/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#include "fix_gsph_rows.h"

#include "atom.h"
#include "memory.h"

#include <algorithm>
#include <cstring>

using namespace LAMMPS_NS;

/* ---------------------------------------------------------------------- */

FixGSPHRows::FixGSPHRows(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {}

/* ---------------------------------------------------------------------- */

FixGSPHRows::~FixGSPHRows()
{
  if (copymode) return;
  if (ncols) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(rows);
}

/* ----------------------------------------------------------------------
   n doubles per atom from now on, the local atoms' rows set by set_arrays
------------------------------------------------------------------------- */

void FixGSPHRows::keep_rows(int n)
{
  ncols = n;
  maxexchange = n;
  if (!n) return;
  restart_peratom = 1;
  FixGSPHRows::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
}

/* ---------------------------------------------------------------------- */

void FixGSPHRows::grow_arrays(int nmax)
{
  memory->grow(rows, nmax, ncols, "gsph:rows");
}

void FixGSPHRows::copy_arrays(int i, int j, int)
{
  memcpy(rows[j], rows[i], ncols * sizeof(double));
}

void FixGSPHRows::set_arrays(int i)
{
  for (int k = 0; k < ncols; k++) rows[i][k] = 0.0;
}

int FixGSPHRows::pack_exchange(int i, double *buf)
{
  memcpy(buf, rows[i], ncols * sizeof(double));
  return ncols;
}

int FixGSPHRows::unpack_exchange(int nlocal, double *buf)
{
  memcpy(rows[nlocal], buf, ncols * sizeof(double));
  return ncols;
}

int FixGSPHRows::pack_restart(int i, double *buf)
{
  buf[0] = ncols + 1;
  memcpy(buf + 1, rows[i], ncols * sizeof(double));
  return ncols + 1;
}

void FixGSPHRows::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  // a row written with fewer values (an earlier version) keeps set_arrays' values at its end
  const int n = std::min(static_cast<int>(extra[nlocal][m]) - 1, ncols);
  memcpy(rows[nlocal], &extra[nlocal][m + 1], std::max(n, 0) * sizeof(double));
}

int FixGSPHRows::size_restart(int)
{
  return ncols + 1;
}

int FixGSPHRows::maxsize_restart()
{
  return ncols + 1;
}

double FixGSPHRows::memory_usage()
{
  return static_cast<double>(atom->nmax) * ncols * sizeof(double);
}
