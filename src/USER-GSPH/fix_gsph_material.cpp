/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#include "fix_gsph_material.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "group.h"

#include "gsph_material.h"

#include <algorithm>
#include <limits>
#include <string>
#include <utility>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ----------------------------------------------------------------------
   fix ID group gsph/material model rho value key value ...
   the model's keywords are forwarded to the numerical core, which validates them
------------------------------------------------------------------------- */

FixGSPHMaterial::FixGSPHMaterial(LAMMPS *lmp, int narg, char **arg) :
    FixGSPHRows(lmp, narg, arg), rho0(0.0), c0(0.0), modulus(0.0), temp0(0.0), heat(false)
{
  if (narg < 4) utils::missing_cmd_args(FLERR, "fix gsph/material", error);
  if (!atom->smd_data_9_flag || !atom->vfrac_flag)
    error->all(FLERR, "Fix gsph/material requires atom_style gsph");
  const std::string modelname = arg[3];
  if ((narg - 4) % 2)
    error->all(FLERR, "Fix gsph/material {}: keywords and values must come in pairs", modelname);

  std::vector<std::pair<std::string, double>> params;
  for (int iarg = 4; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    const double value = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    if (key == "rho") {
      if (!(value > 0.0)) error->all(FLERR, iarg + 1, "Fix gsph/material: rho must be > 0");
      rho0 = value;
      if (modelname != "johnson_cook") continue;    // only adiabatic heating reads it
    } else if (key == "T0") {
      temp0 = value;
      continue;
    }
    params.emplace_back(key, value);
    if (key == "Tr" && temp0 == 0.0) temp0 = value;
  }
  if (rho0 <= 0.0)
    error->all(FLERR, "Fix gsph/material {}: missing required keyword rho", modelname);

  std::string err;
  model = GSPH::create_material(modelname, params, err);
  if (!model) error->all(FLERR, "Fix gsph/material: {}", err);
  c0 = model->wave_speed(rho0);
  modulus = model->bulk_modulus() + 4.0 / 3.0 * model->shear_modulus();
  heat = model->needs_temperature();
  // models with history keep it and their last energy density per atom
  nhist = model->nhistory();
  keep_rows(nhist > 0 ? nhist + 1 : 0);

  if (comm->me == 0)
    utils::logmesg(lmp, "GSPH material {} on group {}: model {}, rho {}, wave speed {:.6g}{}\n", id,
                   group->names[igroup], model->name(), rho0, c0,
                   heat ? fmt::format(", temperature on (T0 {})", temp0) : "");
}

/* ---------------------------------------------------------------------- */

int FixGSPHMaterial::setmask()
{
  return PRE_FORCE;    // only for setup_pre_force
}

/* ---------------------------------------------------------------------- */

void FixGSPHMaterial::init()
{
  if (!atom->rmass_flag) error->all(FLERR, "Fix gsph/material requires per-atom masses");
}

/* ----------------------------------------------------------------------
   masses left at zero (create_atoms) become rho0 * V; negative ones are errors
------------------------------------------------------------------------- */

void FixGSPHMaterial::setup_pre_force(int)
{
  double *rmass = atom->rmass;
  double *vfrac = atom->vfrac;
  double *rho = atom->rho;
  double *temperature = atom->temperature;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (rmass[i] < 0.0)
      error->one(FLERR, "GSPH atom {} has negative mass {}", atom->tag[i], rmass[i]);
    if (!(vfrac[i] > 0.0))
      error->one(FLERR, "GSPH atom {} has volume {}: set a positive volume (set ... volume)",
                 atom->tag[i], vfrac[i]);
    if (rmass[i] == 0.0) rmass[i] = rho0 * vfrac[i];
    if (rho[i] == 0.0) rho[i] = rmass[i] / vfrac[i];
    if (heat && temperature[i] == 0.0) temperature[i] = temp0;
  }
  if (!history_checked) take_history();
  history_checked = true;
}

/* ----------------------------------------------------------------------
   A fix defined again (unfix and fix, e.g. to change the hardening) over atoms that an earlier
   one stressed finds their history at its initial state, which means no stress: the history
   that gives the stress they carry is taken where the model can tell it (the Hencky models:
   j2, johnson_cook); elsewhere a warning says the state starts anew. Restart files bring the
   history back themselves (rows not at the initial state: left alone).
------------------------------------------------------------------------- */

void FixGSPHMaterial::take_history()
{
  const int nh = nhist;
  if (nh == 0) return;
  std::vector<double> fresh(nh);
  model->init_history(fresh.data());
  double **stress = atom->smd_stress, **F = atom->smd_data_9;
  bigint ntaken_local = 0, nlost_local = 0;
  tagint lost_local = MAXTAGINT;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    bool stressed = false;
    for (int k = 0; k < 6; k++) stressed = stressed || stress[i][k] != 0.0;
    if (!stressed || !std::equal(rows[i], rows[i] + nh, fresh.begin())) continue;
    if (model->history_from_stress(F[i], stress[i], rows[i])) {
      ntaken_local++;
    } else {
      nlost_local++;
      lost_local = MIN(lost_local, atom->tag[i]);
    }
  }
  bigint ntaken = 0, nlost = 0;
  tagint lost = MAXTAGINT;
  MPI_Allreduce(&ntaken_local, &ntaken, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  MPI_Allreduce(&nlost_local, &nlost, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  MPI_Allreduce(&lost_local, &lost, 1, MPI_LMP_TAGINT, MPI_MIN, world);
  if (comm->me != 0) return;
  if (ntaken > 0)
    utils::logmesg(lmp,
                   "Fix gsph/material {}: {} atoms carry stress from before this fix: their "
                   "{} history is taken from it\n",
                   id, ntaken, model->name());
  if (nlost > 0)
    error->warning(FLERR,
                   "Fix gsph/material {}: {} atoms (e.g. atom {}) carry stress from before this "
                   "fix, but model {} cannot take its history from it: their state starts anew "
                   "(write_restart and read_restart keep it)",
                   id, nlost, lost, model->name());
}

/* ---------------------------------------------------------------------- */

// a particle's history starts as the model's initial state, its last energy unknown
void FixGSPHMaterial::set_arrays(int i)
{
  model->init_history(rows[i]);
  rows[i][nhist] = std::numeric_limits<double>::quiet_NaN();
}
