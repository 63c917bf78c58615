/* wetjam — per-atom capillary-bridge history for pair style wet/capillary.
 *
 *   fix ID group wet/bridges [max N] [file bridges.txt|none]
 *   fix_modify ID read bridges.txt
 *   fix_modify ID write bridges.txt
 *
 * Each atom keeps the ids of the atoms it is bridged to (SPEC §2: the bridge flag of a
 * pair). Both atoms of a bridged pair hold the other's id; the pair style updates the
 * list of every owned atom from a full neighbour list, so the two copies agree. The
 * lists migrate with their atoms (exchange, sorting) and go into restart files.
 */
#ifdef FIX_CLASS
// clang-format off
FixStyle(wet/bridges,FixWetBridges);
// clang-format on
#else

#ifndef WETJAM_FIX_WET_BRIDGES_H
#define WETJAM_FIX_WET_BRIDGES_H

#include "fix.h"

#include <string>
#include <utility>
#include <vector>

namespace LAMMPS_NS {

class FixWetBridges : public Fix {
 public:
  FixWetBridges(class LAMMPS *, int, char **);
  ~FixWetBridges() override;
  int setmask() override;
  void init() override;
  int modify_param(int, char **) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

  /// Replace all bridges by those listed in a bridges file (ids i < j per line).
  void read_bridges(const std::string &path);
  /// Write the current bridges, sorted, one "i j" line per pair with i < j.
  void write_bridges(const std::string &path);
  /// All bridged pairs (i < j), gathered on every rank, sorted.
  std::vector<std::pair<tagint, tagint>> gather_bridges();

  int maxpartner;     // capacity of each atom's list
  int *npartner;      // number of bridge partners of each atom
  tagint **partner;   // ids of the partners

 private:
  void add_partner(int i, tagint j);
};

}  // namespace LAMMPS_NS

#endif
#endif
