/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Distributed under the GNU General Public License (as LAMMPS).
------------------------------------------------------------------------- */

#include "atom_vec_gsph.h"

#include "atom.h"
#include "error.h"

#include "gsph_tensor.h"

#include <cmath>
#include <cstring>
#include <map>

using namespace LAMMPS_NS;

static constexpr int NDEFGRAD = 9;
static constexpr int NSTRESS = 6;

namespace {
// names understood by compute property/atom (and so by dump custom through c_ID[*])
enum {
  X0,
  Y0,
  Z0,
  VREF,
  VOL,
  SUPPORT,
  RHO,
  FXX,
  FXY,
  FXZ,
  FYX,
  FYY,
  FYZ,
  FZX,
  FZY,
  FZZ,
  JDET,
  SXX,
  SYY,
  SZZ,
  SXY,
  SXZ,
  SYZ,
  SEQ,
  PRESSURE,
  EPSP,
  EPSP_RATE,
  TEMP,
  DAMAGE,
  BODY
};
const std::map<std::string, int> &property_names()
{
  static const std::map<std::string, int> names = {{"x0", X0},
                                                   {"y0", Y0},
                                                   {"z0", Z0},
                                                   {"vref", VREF},
                                                   {"vol", VOL},
                                                   {"support", SUPPORT},
                                                   {"rho", RHO},
                                                   {"Fxx", FXX},
                                                   {"Fxy", FXY},
                                                   {"Fxz", FXZ},
                                                   {"Fyx", FYX},
                                                   {"Fyy", FYY},
                                                   {"Fyz", FYZ},
                                                   {"Fzx", FZX},
                                                   {"Fzy", FZY},
                                                   {"Fzz", FZZ},
                                                   {"J", JDET},
                                                   {"sxx", SXX},
                                                   {"syy", SYY},
                                                   {"szz", SZZ},
                                                   {"sxy", SXY},
                                                   {"sxz", SXZ},
                                                   {"syz", SYZ},
                                                   {"seq", SEQ},
                                                   {"pressure", PRESSURE},
                                                   {"epsp", EPSP},
                                                   {"epsp_rate", EPSP_RATE},
                                                   {"temp", TEMP},
                                                   {"damage", DAMAGE},
                                                   {"body", BODY}};
  return names;
}
}    // namespace

/* ---------------------------------------------------------------------- */

AtomVecGSPH::AtomVecGSPH(LAMMPS *lmp) :
    AtomVec(lmp), rmass(nullptr), vfrac(nullptr), radius(nullptr), rho(nullptr), eps_p(nullptr),
    eps_p_rate(nullptr), temperature(nullptr), damage(nullptr), x0(nullptr), defgrad(nullptr),
    stress(nullptr), molecule(nullptr)
{
  molecular = Atom::ATOMIC;
  mass_type = PER_ATOM;

  atom->rmass_flag = atom->vfrac_flag = atom->radius_flag = atom->x0_flag = 1;
  atom->rho_flag = atom->molecule_flag = atom->temperature_flag = atom->damage_flag = 1;
  atom->smd_data_9_flag = atom->smd_stress_flag = 1;
  atom->eff_plastic_strain_flag = atom->eff_plastic_strain_rate_flag = 1;

  // clang-format off
  fields_grow = {"rmass", "vfrac", "radius", "x0", "rho", "molecule", "smd_data_9", "smd_stress",
    "eff_plastic_strain", "eff_plastic_strain_rate", "temperature", "damage"};
  fields_copy = fields_grow;
  // ghosts need what the shape functions and the contact test read; state that changes
  // during a run (volume at resets) is communicated by the GSPH fixes when it changes
  fields_border = {"rmass", "vfrac", "radius", "molecule", "x0"};
  fields_border_vel = {"rmass", "vfrac", "radius", "molecule", "x0"};
  fields_exchange = fields_grow;
  fields_restart = fields_grow;
  fields_create = fields_grow;
  fields_data_atom = {"id", "type", "molecule", "vfrac", "rmass", "radius", "x"};
  fields_data_vel = {"id", "v"};
  // clang-format on

  atom->add_peratom_change_columns("smd_data_9", NDEFGRAD);
  atom->add_peratom_change_columns("smd_stress", NSTRESS);

  setup_fields();
}

/* ---------------------------------------------------------------------- */

void AtomVecGSPH::grow_pointers()
{
  rmass = atom->rmass;
  vfrac = atom->vfrac;
  radius = atom->radius;
  rho = atom->rho;
  x0 = atom->x0;
  molecule = atom->molecule;
  defgrad = atom->smd_data_9;
  stress = atom->smd_stress;
  eps_p = atom->eff_plastic_strain;
  eps_p_rate = atom->eff_plastic_strain_rate;
  temperature = atom->temperature;
  damage = atom->damage;
}

/* ----------------------------------------------------------------------
   undeformed, unstressed state with the reference at the current position
------------------------------------------------------------------------- */

void AtomVecGSPH::reset_state(int i)
{
  for (int k = 0; k < 3; k++) x0[i][k] = x[i][k];
  for (int k = 0; k < NDEFGRAD; k++) defgrad[i][k] = (k % 4 == 0) ? 1.0 : 0.0;
  for (int k = 0; k < NSTRESS; k++) stress[i][k] = 0.0;
  eps_p[i] = eps_p_rate[i] = damage[i] = 0.0;
  rho[i] = (vfrac[i] > 0.0) ? rmass[i] / vfrac[i] : 0.0;
}

/* ----------------------------------------------------------------------
   create_atoms gives no volume, mass or support: the user must `set` them; GSPH's fixes
   refuse to run on particles left at zero
------------------------------------------------------------------------- */

void AtomVecGSPH::create_atom_post(int ilocal)
{
  vfrac[ilocal] = rmass[ilocal] = radius[ilocal] = 0.0;
  molecule[ilocal] = 1;
  temperature[ilocal] = 0.0;
  reset_state(ilocal);
}

/* ----------------------------------------------------------------------
   Atoms line: atom-ID atom-type body volume mass support-radius x y z
------------------------------------------------------------------------- */

void AtomVecGSPH::data_atom_post(int ilocal)
{
  const tagint id = atom->tag[ilocal];
  if (!(vfrac[ilocal] > 0.0))
    error->one(FLERR, "Invalid volume {} for atom {} in Atoms section of data file: must be > 0",
               vfrac[ilocal], id);
  if (!(rmass[ilocal] > 0.0))
    error->one(FLERR, "Invalid mass {} for atom {} in Atoms section of data file: must be > 0",
               rmass[ilocal], id);
  if (!(radius[ilocal] > 0.0))
    error->one(FLERR,
               "Invalid support radius {} for atom {} in Atoms section of data file: must be > 0",
               radius[ilocal], id);
  temperature[ilocal] = 0.0;
  reset_state(ilocal);
}

/* ---------------------------------------------------------------------- */

int AtomVecGSPH::property_atom(const std::string &name)
{
  const auto &names = property_names();
  auto it = names.find(name);
  return (it == names.end()) ? -1 : it->second;
}

/* ----------------------------------------------------------------------
   pack a per-atom quantity for compute property/atom
------------------------------------------------------------------------- */

void AtomVecGSPH::pack_property_atom(int index, double *buf, int nvalues, int groupbit)
{
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  int n = 0;
  for (int i = 0; i < nlocal; i++, n += nvalues) {
    if (!(mask[i] & groupbit)) {
      buf[n] = 0.0;
      continue;
    }
    const double *F = defgrad[i];
    const double *s = stress[i];
    double v = 0.0;
    switch (index) {
      case X0:
      case Y0:
      case Z0:
        v = x0[i][index - X0];
        break;
      case VREF:
        v = vfrac[i];
        break;
      case VOL:
        v = (rho[i] > 0.0) ? rmass[i] / rho[i] : vfrac[i];
        break;
      case SUPPORT:
        v = radius[i];
        break;
      case RHO:
        v = rho[i];
        break;
      case JDET:
        v = GSPH::det3(F);
        break;
      case SEQ: {
        const double p = (s[0] + s[1] + s[2]) / 3.0;
        const double d0 = s[0] - p, d1 = s[1] - p, d2 = s[2] - p;
        v = std::sqrt(
            1.5 * (d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5])));
        break;
      }
      case PRESSURE:
        v = -(s[0] + s[1] + s[2]) / 3.0;
        break;
      case EPSP:
        v = eps_p[i];
        break;
      case EPSP_RATE:
        v = eps_p_rate[i];
        break;
      case TEMP:
        v = temperature[i];
        break;
      case DAMAGE:
        v = damage[i];
        break;
      case BODY:
        v = static_cast<double>(molecule[i]);
        break;
      default:
        if (index >= FXX && index <= FZZ)
          v = F[index - FXX];
        else if (index >= SXX && index <= SYZ)
          v = s[index - SXX];
    }
    buf[n] = v;
  }
}
