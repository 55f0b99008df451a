/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
------------------------------------------------------------------------- */
#include "gsph_version.h"

const char *GSPH::version()
{
  return "0.1.0";
}

const char *const GSPH::cite_gsph =
    "USER-GSPH package (Galerkin SPH with MLS shape functions and stabilized conforming nodal "
    "integration):\n\n"
    "@Article{Wong_Shie_GSPH,\n"
    " author = {S. Wong and Y. Shie},\n"
    " title = {Large Deformation Analysis with {Galerkin} based Smoothed Particle "
    "Hydrodynamics},\n"
    " journal = {CMES: Computer Modeling in Engineering \\& Sciences}\n"
    "}\n\n"
    "@Article{Chen2001SCNI,\n"
    " author = {J.-S. Chen and C.-T. Wu and S. Yoon and Y. You},\n"
    " title = {A stabilized conforming nodal integration for {Galerkin} mesh-free methods},\n"
    " journal = {Int. J. Numer. Meth. Engng},\n"
    " volume = 50, pages = {435--466}, year = 2001\n"
    "}\n\n";
