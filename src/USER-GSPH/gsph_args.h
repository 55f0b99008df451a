/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#ifndef LMP_GSPH_ARGS_H
#define LMP_GSPH_ARGS_H

#include "error.h"

#include <cstring>
#include <initializer_list>
#include <string>

namespace GSPH {

// The position of a keyword's value among its named choices (callers order them as their
// enums), or an error naming the style, the keyword and the choices: "Fix gsph/wall: unknown
// hold X: use face or centre". iarg: the value's argument index, for LAMMPS's pointer.
inline int choice(LAMMPS_NS::Error *error, const char *style, int iarg, const std::string &kw,
                  const char *val, std::initializer_list<const char *> choices)
{
  std::string list;
  int k = 0;
  const int n = static_cast<int>(choices.size());
  for (const char *c : choices) {
    if (strcmp(val, c) == 0) return k;
    list += (k == 0) ? "" : (k + 1 == n) ? " or " : ", ";
    list += c;
    k++;
  }
  error->all(FLERR, iarg, "{}: unknown {} {}: use {}", style, kw, val, list);
  return -1;
}

}    // namespace GSPH

#endif
