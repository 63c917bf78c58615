/* wetjam — pair style wet/capillary, see pair_wet_capillary.h and lammps/wet_law.h. */

#include "pair_wet_capillary.h"

#include "fix_wet_bridges.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

PairWetCapillary::PairWetCapillary(LAMMPS *lmp) :
    Pair(lmp), d_c(0.0), maxrad(0.0), bridges(nullptr), convention_int(0)
{
  single_enable = 0;
  restartinfo = 1;
  // full neighbour list: the f.r virial would count ghost images wrongly
  no_virial_fdotr_compute = 1;
  nextra = 4;
  pvector = new double[nextra];
  for (int k = 0; k < nextra; k++) pvector[k] = 0.0;
}

PairWetCapillary::~PairWetCapillary()
{
  delete[] pvector;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

void PairWetCapillary::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;
}

void PairWetCapillary::settings(int narg, char **arg)
{
  if (narg < 5)
    error->all(FLERR,
               "Illegal pair_style wet/capillary command: expected k_n xi_n Gamma_s theta V_b "
               "[d_c VALUE] [convention paper|willett]");
  params.k_n = utils::numeric(FLERR, arg[0], false, lmp);
  params.xi_n = utils::numeric(FLERR, arg[1], false, lmp);
  params.gamma_s = utils::numeric(FLERR, arg[2], false, lmp);
  params.theta = utils::numeric(FLERR, arg[3], false, lmp);
  params.v_b = utils::numeric(FLERR, arg[4], false, lmp);
  params.d_c_override = -1.0;
  params.convention = wetjam::Convention::Paper;
  int iarg = 5;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "d_c") == 0 && iarg + 1 < narg) {
      params.d_c_override = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (params.d_c_override < 0.0) error->all(FLERR, "pair wet/capillary: d_c must be >= 0");
      iarg += 2;
    } else if (strcmp(arg[iarg], "convention") == 0 && iarg + 1 < narg) {
      if (strcmp(arg[iarg + 1], "paper") == 0)
        params.convention = wetjam::Convention::Paper;
      else if (strcmp(arg[iarg + 1], "willett") == 0)
        params.convention = wetjam::Convention::Willett;
      else
        error->all(FLERR, "pair wet/capillary: convention must be paper or willett");
      iarg += 2;
    } else {
      error->all(FLERR, "Illegal pair_style wet/capillary keyword {}", arg[iarg]);
    }
  }
  if (params.k_n <= 0.0) error->all(FLERR, "pair wet/capillary: k_n must be > 0");
  if (params.xi_n < 0.0) error->all(FLERR, "pair wet/capillary: xi_n must be >= 0");
  if (params.gamma_s < 0.0) error->all(FLERR, "pair wet/capillary: Gamma_s must be >= 0");
  if (params.is_wet() && params.v_b <= 0.0)
    error->all(FLERR, "pair wet/capillary: V_b must be > 0 when Gamma_s > 0");
  d_c = params.is_wet() ? params.rupture_distance() : 0.0;
  convention_int = params.convention == wetjam::Convention::Paper ? 0 : 1;
}

void PairWetCapillary::coeff(int narg, char **arg)
{
  if (narg != 2) error->all(FLERR, "Incorrect args for pair coefficients: use pair_coeff * *");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) setflag[i][j] = 1, count++;
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

void PairWetCapillary::init_style()
{
  if (!atom->radius_flag) error->all(FLERR, "Pair wet/capillary requires atom_style sphere");
  if (!comm->ghost_velocity)
    error->all(FLERR, "Pair wet/capillary requires ghost velocities: use comm_modify vel yes");

  // the wet law keeps a per-atom history and needs every pair seen by both owners (a full
  // list); the dry law has none, and a half list evaluates each pair once
  const int irequest = neighbor->request(this, instance_me);
  if (params.is_wet()) {
    neighbor->requests[irequest]->half = 0;
    neighbor->requests[irequest]->full = 1;
  }

  bridges = nullptr;
  if (params.is_wet()) {
    for (int k = 0; k < modify->nfix; k++)
      if (strcmp(modify->fix[k]->style, "wet/bridges") == 0) {
        if (bridges) error->all(FLERR, "Pair wet/capillary: more than one fix wet/bridges");
        bridges = dynamic_cast<FixWetBridges *>(modify->fix[k]);
      }
    if (!bridges)
      error->all(FLERR,
                 "Pair wet/capillary with Gamma_s > 0 needs a bridge history: "
                 "fix ID all wet/bridges");
  }

  double mine = 0.0;
  for (int i = 0; i < atom->nlocal; i++) mine = MAX(mine, atom->radius[i]);
  MPI_Allreduce(&mine, &maxrad, 1, MPI_DOUBLE, MPI_MAX, world);
  if (maxrad <= 0.0) maxrad = 0.5;
}

double PairWetCapillary::init_one(int, int)
{
  // largest reach of the law: sigma_ij + d_c for the largest pair (SPEC §2)
  return 2.0 * maxrad + d_c;
}

/* The wet law (paper Eqs. 3, 5-7) on a full neighbour list, each owner updating its own
 * copy of the pair's bridge flag (fix wet/bridges). */
void PairWetCapillary::eval_wet(int eflag)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  const double *radius = atom->radius;
  const tagint *tag = atom->tag;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  const double k_n = params.k_n, xi_n = params.xi_n;
  double nbridge = 0.0, ncon = 0.0, nplus = 0.0, nminus = 0.0;

  // scratch for the new partner list of atom i
  const int maxp = bridges->maxpartner;
  tagint *newp = new tagint[maxp];
  wetjam::PairCoeffs cached{};
  double cached_di = -1.0, cached_dj = -1.0;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double di = 2.0 * radius[i];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    int nnew = 0;
    double fx = 0.0, fy = 0.0, fz = 0.0;
    // old partner list of i; it was written in neighbour-list order, so the next
    // partner is usually found at the cursor
    const int npi = bridges->npartner[i];
    const tagint *pi = bridges->partner[i];
    int cursor = 0;

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xi - x[j][0];
      const double dely = yi - x[j][1];
      const double delz = zi - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double dj = 2.0 * radius[j];
      const double sigma = 0.5 * (di + dj);
      const double range = sigma + d_c;
      // cheap rejection with a margin; the law itself decides near the boundary
      if (rsq > range * range * (1.0 + 1e-10)) continue;

      const double r = sqrt(rsq);
      const double delta = sigma - r;

      bool bridge = false;
      {
        const tagint tj = tag[j];
        if (cursor < npi && pi[cursor] == tj) {
          bridge = true;
          cursor++;
        } else {
          for (int k = 0; k < npi; k++)
            if (pi[k] == tj) {
              bridge = true;
              cursor = k + 1;
              break;
            }
        }
        if (delta < 0.0 && !bridge) continue;    // apart and unbridged: nothing to do
      }

      const double rinv = 1.0 / r;
      const double nx = delx * rinv, ny = dely * rinv, nz = delz * rinv;
      const double vn = (v[i][0] - v[j][0]) * nx + (v[i][1] - v[j][1]) * ny +
          (v[i][2] - v[j][2]) * nz;

      // the coefficients depend on the two diameters only: keep the last pair's
      if (di != cached_di || dj != cached_dj) {
        cached = wetjam::pair_coeffs(params, di, dj);
        cached_di = di;
        cached_dj = dj;
      }
      const wetjam::PairForce pf = wetjam::wet_pair(k_n, xi_n, cached, delta, vn, bridge);
      if (pf.bridge) {
        if (nnew >= maxp)
          error->one(FLERR,
                     "Pair wet/capillary: atom {} has more than {} bridges; raise "
                     "'max' of fix wet/bridges",
                     tag[i], maxp);
        newp[nnew++] = tag[j];
      }

      const double fscalar = pf.f_static + pf.f_damp;
      const double fpair = fscalar * rinv;    // force on i is fpair * del
      fx += delx * fpair;
      fy += dely * fpair;
      fz += delz * fpair;

      // each pair is met twice (once by each owner): count it on the lower id
      if (tag[i] < tag[j]) {
        if (pf.bridge) nbridge += 1.0;
        if (pf.f_static != 0.0 || pf.f_damp != 0.0) ncon += 1.0;
        if (pf.f_static > 0.0) nplus += 1.0;
        if (pf.f_static < 0.0) nminus += 1.0;
      }

      if (evflag) {
        const double evdwl = eflag ? wetjam::elastic_energy(k_n, delta) : 0.0;
        ev_tally_full(i, evdwl, 0.0, fpair, delx, dely, delz);
      }
    }
    f[i][0] += fx;
    f[i][1] += fy;
    f[i][2] += fz;

    bridges->npartner[i] = nnew;
    tagint *pout = bridges->partner[i];
    for (int k = 0; k < nnew; k++) pout[k] = newp[k];
  }
  delete[] newp;

  pvector[BRIDGES] = nbridge;
  pvector[NCON] = ncon;
  pvector[NPLUS] = nplus;
  pvector[NMINUS] = nminus;
}

/* The dry law (Gamma_s = 0, paper Eq. 5 with Eq. 3) on a half neighbour list: each pair is
 * evaluated once and its force put on both atoms (on a ghost j only with newton on; with
 * newton off a pair across ranks is met by both owners, each keeping its own side). The
 * same law (wet_law.h) and counts as a full list would give, with half the pair visits. */
void PairWetCapillary::eval_dry(int eflag)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  const double *radius = atom->radius;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  const double k_n = params.k_n, xi_n = params.xi_n;
  double ncon = 0.0, nplus = 0.0;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double di = 2.0 * radius[i];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double fx = 0.0, fy = 0.0, fz = 0.0;

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xi - x[j][0];
      const double dely = yi - x[j][1];
      const double delz = zi - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double sigma = 0.5 * (di + 2.0 * radius[j]);
      // as in eval_wet: a cheap rejection with a margin, then D < 0 is apart
      if (rsq > sigma * sigma * (1.0 + 1e-10)) continue;
      const double r = sqrt(rsq);
      const double delta = sigma - r;
      if (delta < 0.0) continue;
      const double rinv = 1.0 / r;
      const double nx = delx * rinv, ny = dely * rinv, nz = delz * rinv;
      const double vn = (v[i][0] - v[j][0]) * nx + (v[i][1] - v[j][1]) * ny +
          (v[i][2] - v[j][2]) * nz;
      const wetjam::PairForce pf = wetjam::dry_pair(k_n, xi_n, delta, vn);
      const double fpair = (pf.f_static + pf.f_damp) * rinv;    // force on i is fpair * del
      fx += delx * fpair;
      fy += dely * fpair;
      fz += delz * fpair;
      const bool other_side = newton_pair || j < nlocal;
      if (other_side) {
        f[j][0] -= delx * fpair;
        f[j][1] -= dely * fpair;
        f[j][2] -= delz * fpair;
      }
      // a pair across ranks with newton off is met on both: count it on the lower id
      if (other_side || tag[i] < tag[j]) {
        if (pf.f_static != 0.0 || pf.f_damp != 0.0) ncon += 1.0;
        if (pf.f_static > 0.0) nplus += 1.0;
      }
      if (evflag) {
        const double evdwl = eflag ? wetjam::elastic_energy(k_n, delta) : 0.0;
        ev_tally(i, j, nlocal, newton_pair, evdwl, 0.0, fpair, delx, dely, delz);
      }
    }
    f[i][0] += fx;
    f[i][1] += fy;
    f[i][2] += fz;
  }

  pvector[BRIDGES] = 0.0;
  pvector[NCON] = ncon;
  pvector[NPLUS] = nplus;
  pvector[NMINUS] = 0.0;
}

void PairWetCapillary::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (params.is_wet())
    eval_wet(eflag);
  else
    eval_dry(eflag);
}

void PairWetCapillary::write_restart(FILE *fp)
{
  write_restart_settings(fp);
}

void PairWetCapillary::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) setflag[i][j] = 1;
}

void PairWetCapillary::write_restart_settings(FILE *fp)
{
  fwrite(&params.k_n, sizeof(double), 1, fp);
  fwrite(&params.xi_n, sizeof(double), 1, fp);
  fwrite(&params.gamma_s, sizeof(double), 1, fp);
  fwrite(&params.theta, sizeof(double), 1, fp);
  fwrite(&params.v_b, sizeof(double), 1, fp);
  fwrite(&params.d_c_override, sizeof(double), 1, fp);
  fwrite(&convention_int, sizeof(int), 1, fp);
}

void PairWetCapillary::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    utils::sfread(FLERR, &params.k_n, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &params.xi_n, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &params.gamma_s, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &params.theta, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &params.v_b, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &params.d_c_override, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &convention_int, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&params.k_n, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&params.xi_n, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&params.gamma_s, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&params.theta, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&params.v_b, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&params.d_c_override, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&convention_int, 1, MPI_INT, 0, world);
  params.convention = convention_int == 0 ? wetjam::Convention::Paper : wetjam::Convention::Willett;
  d_c = params.is_wet() ? params.rupture_distance() : 0.0;
}

void *PairWetCapillary::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "k_n") == 0) return &params.k_n;
  if (strcmp(name, "xi_n") == 0) return &params.xi_n;
  if (strcmp(name, "gamma_s") == 0) return &params.gamma_s;
  if (strcmp(name, "d_c") == 0) return &d_c;
  return nullptr;
}
