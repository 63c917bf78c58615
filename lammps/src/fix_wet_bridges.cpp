/* wetjam — per-atom capillary-bridge history, see fix_wet_bridges.h. */

#include "fix_wet_bridges.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"
#include "update.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_map>

using namespace LAMMPS_NS;
using namespace FixConst;

FixWetBridges::FixWetBridges(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), maxpartner(32), npartner(nullptr), partner(nullptr)
{
  if (!atom->radius_flag) error->all(FLERR, "Fix wet/bridges requires atom_style sphere");

  std::string infile;
  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "max") == 0 && iarg + 1 < narg) {
      maxpartner = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      if (maxpartner < 1) error->all(FLERR, "Fix wet/bridges: max must be >= 1");
      iarg += 2;
    } else if (strcmp(arg[iarg], "file") == 0 && iarg + 1 < narg) {
      infile = arg[iarg + 1];
      iarg += 2;
    } else {
      error->all(FLERR, "Illegal fix wet/bridges command: expected [max N] [file PATH]");
    }
  }

  restart_peratom = 1;
  create_attribute = 1;
  maxexchange = 1 + maxpartner;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; i++) npartner[i] = 0;

  if (!infile.empty() && infile != "none") read_bridges(infile);
}

FixWetBridges::~FixWetBridges()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(npartner);
  memory->destroy(partner);
}

int FixWetBridges::setmask()
{
  return 0;
}

void FixWetBridges::init() {}

int FixWetBridges::modify_param(int narg, char **arg)
{
  if (narg >= 2 && strcmp(arg[0], "read") == 0) {
    read_bridges(arg[1]);
    return 2;
  }
  if (narg >= 2 && strcmp(arg[0], "write") == 0) {
    write_bridges(arg[1]);
    return 2;
  }
  return 0;
}

void FixWetBridges::add_partner(int i, tagint j)
{
  for (int k = 0; k < npartner[i]; k++)
    if (partner[i][k] == j) return;
  if (npartner[i] >= maxpartner)
    error->one(FLERR, "Fix wet/bridges: atom {} has more than {} bridges; raise 'max'",
               atom->tag[i], maxpartner);
  partner[i][npartner[i]++] = j;
}

void FixWetBridges::read_bridges(const std::string &path)
{
  // rank 0 parses, every rank keeps the pairs touching its own atoms
  std::vector<tagint> flat;
  int ok = 1;
  std::string msg;
  if (comm->me == 0) {
    std::ifstream in(path);
    if (!in) {
      ok = 0;
      msg = "cannot open bridges file " + path;
    }
    std::string line;
    long lineno = 0;
    while (ok && std::getline(in, line)) {
      lineno++;
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      std::istringstream ss(line);
      long long a, b;
      if (!(ss >> a >> b) || a < 1 || b < 1 || a == b) {
        ok = 0;
        msg = path + ":" + std::to_string(lineno) + ": expected two distinct atom ids";
        break;
      }
      flat.push_back(static_cast<tagint>(std::min(a, b)));
      flat.push_back(static_cast<tagint>(std::max(a, b)));
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, world);
  if (!ok) error->all(FLERR, "Fix wet/bridges: {}", msg);
  bigint n = flat.size();
  MPI_Bcast(&n, 1, MPI_LMP_BIGINT, 0, world);
  flat.resize(n);
  if (n) MPI_Bcast(flat.data(), n, MPI_LMP_TAGINT, 0, world);

  const int nlocal = atom->nlocal;
  std::unordered_map<tagint, int> local;
  local.reserve(2 * nlocal);
  for (int i = 0; i < nlocal; i++) local[atom->tag[i]] = i;
  for (int i = 0; i < nlocal; i++) npartner[i] = 0;

  bigint found = 0;
  for (bigint k = 0; k < n; k += 2) {
    const tagint a = flat[k], b = flat[k + 1];
    auto ia = local.find(a);
    auto ib = local.find(b);
    if (ia != local.end()) add_partner(ia->second, b), found++;
    if (ib != local.end()) add_partner(ib->second, a), found++;
  }
  bigint total = 0;
  MPI_Allreduce(&found, &total, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (total != n) error->all(FLERR, "Fix wet/bridges: {} names atom ids not in the system", path);
  if (comm->me == 0)
    utils::logmesg(lmp, "Fix wet/bridges: read {} bridges from {}\n", n / 2, path);
}

std::vector<std::pair<tagint, tagint>> FixWetBridges::gather_bridges()
{
  std::vector<tagint> mine;
  for (int i = 0; i < atom->nlocal; i++)
    for (int k = 0; k < npartner[i]; k++)
      if (atom->tag[i] < partner[i][k]) {
        mine.push_back(atom->tag[i]);
        mine.push_back(partner[i][k]);
      }
  int nmine = mine.size();
  std::vector<int> counts(comm->nprocs), displs(comm->nprocs);
  MPI_Allgather(&nmine, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  int total = 0;
  for (int p = 0; p < comm->nprocs; p++) displs[p] = total, total += counts[p];
  std::vector<tagint> all(total);
  MPI_Allgatherv(mine.data(), nmine, MPI_LMP_TAGINT, all.data(), counts.data(), displs.data(),
                 MPI_LMP_TAGINT, world);
  std::vector<std::pair<tagint, tagint>> pairs;
  pairs.reserve(total / 2);
  for (int k = 0; k < total; k += 2) pairs.emplace_back(all[k], all[k + 1]);
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

void FixWetBridges::write_bridges(const std::string &path)
{
  const auto pairs = gather_bridges();
  int ok = 1;
  if (comm->me == 0) {
    FILE *fp = fopen(path.c_str(), "w");
    if (!fp) {
      ok = 0;
    } else {
      fmt::print(fp, "# wetjam bridges: one bridged pair per line, LAMMPS atom ids i < j\n");
      fmt::print(fp, "# step {} count {}\n", update->ntimestep, pairs.size());
      for (const auto &p : pairs) fmt::print(fp, "{} {}\n", p.first, p.second);
      fclose(fp);
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, world);
  if (!ok) error->all(FLERR, "Fix wet/bridges: cannot write {}", path);
}

void FixWetBridges::grow_arrays(int nmax)
{
  memory->grow(npartner, nmax, "wet/bridges:npartner");
  memory->grow(partner, nmax, maxpartner, "wet/bridges:partner");
}

void FixWetBridges::copy_arrays(int i, int j, int /*delflag*/)
{
  npartner[j] = npartner[i];
  for (int k = 0; k < npartner[i]; k++) partner[j][k] = partner[i][k];
}

void FixWetBridges::set_arrays(int i)
{
  npartner[i] = 0;
}

int FixWetBridges::pack_exchange(int i, double *buf)
{
  int m = 0;
  buf[m++] = npartner[i];
  for (int k = 0; k < npartner[i]; k++) buf[m++] = ubuf(partner[i][k]).d;
  return m;
}

int FixWetBridges::unpack_exchange(int nlocal, double *buf)
{
  int m = 0;
  npartner[nlocal] = static_cast<int>(buf[m++]);
  for (int k = 0; k < npartner[nlocal]; k++) partner[nlocal][k] = (tagint) ubuf(buf[m++]).i;
  return m;
}

int FixWetBridges::pack_restart(int i, double *buf)
{
  // buf[0] is the size of this fix's record, as the restart reader expects
  int m = 1;
  buf[m++] = npartner[i];
  for (int k = 0; k < npartner[i]; k++) buf[m++] = ubuf(partner[i][k]).d;
  buf[0] = m;
  return m;
}

void FixWetBridges::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  const int n = static_cast<int>(extra[nlocal][m++]);
  if (n > maxpartner)
    error->one(FLERR, "Fix wet/bridges: restart has an atom with {} bridges; raise 'max'", n);
  npartner[nlocal] = n;
  for (int k = 0; k < n; k++) partner[nlocal][k] = (tagint) ubuf(extra[nlocal][m++]).i;
}

int FixWetBridges::size_restart(int i)
{
  return 2 + npartner[i];
}

int FixWetBridges::maxsize_restart()
{
  return 2 + maxpartner;
}

double FixWetBridges::memory_usage()
{
  return (double) atom->nmax * (sizeof(int) + maxpartner * sizeof(tagint));
}
