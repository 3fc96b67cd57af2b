#pragma once
// Engine checkpoints (issue 8): one small HDF5 file per checkpoint, written by one rank, read by all.
//
// File layout:
//   /      attributes tfsi_checkpoint_format_version (int64) = 1, time (double, s), step (int64),
//          run (string: the run name)
//   /real/<name>     double  [n]   flat arrays (3 per particle for vectors, in the documented order)
//   /integer/<name>  int64   [n]
// What the arrays mean is the engine's business (engine/src/checkpoint_state.*); this module only stores
// named arrays, atomically: the file is written as <path>.tmp and renamed, so a crash while writing leaves
// the previous checkpoint untouched and never a half-written one under the final name.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tfsi::output {

struct Checkpoint {
  double time = 0.0;
  std::int64_t step = 0;
  std::string run;
  std::map<std::string, std::vector<double>> real;
  std::map<std::string, std::vector<std::int64_t>> integer;
};

// Serial (call on one rank). Throws OutputError naming the file on failure; nothing is left under path then.
void write_checkpoint(const std::string& path, const Checkpoint& c);
// Serial, read-only; every rank may call it. Throws OutputError naming the file and the broken item.
Checkpoint read_checkpoint(const std::string& path);

// The checkpoints of run `run` in folder `dir` (files <run>_checkpoint_<index>.h5), with their times,
// sorted by time. Files that cannot be read are skipped.
struct CheckpointEntry {
  double time;
  std::int64_t step;
  std::string path;
};
std::vector<CheckpointEntry> list_checkpoints(const std::string& dir, const std::string& run);
// Removes what an interrupted write_checkpoint of run `run` left in `dir` (<run>_checkpoint_*.h5.tmp: a
// process killed while writing cannot remove its own). Serial; returns how many files it removed.
// Call it only where no checkpoint of this run is being written.
int remove_interrupted_checkpoints(const std::string& dir, const std::string& run);
// The file name of the checkpoint taken at `step`.
std::string checkpoint_path(const std::string& dir, const std::string& run, std::int64_t step);

}  // namespace tfsi::output
