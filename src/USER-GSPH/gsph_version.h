/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
------------------------------------------------------------------------- */
#ifndef GSPH_VERSION_H
#define GSPH_VERSION_H

namespace GSPH {
const char *version();
// citation registered with LAMMPS's citeme by the GSPH styles
extern const char *const cite_gsph;
}    // namespace GSPH

#endif
