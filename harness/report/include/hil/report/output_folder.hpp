// An output folder that appears whole or not at all: written as `.NAME.partial-PID` beside its final name
// and renamed when complete (README, docs/reliability.md). The one mechanism for runs, `hil calibrate`
// and `hil characterize`.
#pragma once

#include <filesystem>
#include <string>

namespace hil::harness {

class OutputFolder {
 public:
  // Empty `final_dir`: a folder that writes nothing (enabled() is false). Throws std::invalid_argument
  // when the folder exists and `force` is not set. Removes first the partial folders that runs killed with
  // SIGKILL left beside it (their owner is dead), never one of a live run.
  OutputFolder(const std::filesystem::path& final_dir, bool force);
  // Removes the partial folder unless commit() renamed it.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  bool enabled() const { return !partial_.empty(); }
  // Where a file of the folder is written until commit().
  std::filesystem::path file(const std::string& name) const { return partial_ / name; }
  const std::filesystem::path& partial_dir() const { return partial_; }
  // Renames the folder to its final name (replacing an old one with force).
  void commit();
  // In a process made by fork() (a branch of a run, docs/fault-injection.md, "Prefix reuse"): becomes the
  // folder `final_dir` instead, its partial folder a copy of the parent's, and every descriptor of this
  // process open on a file of the parent's partial folder now writes on the copy, at the same offset.
  // What a writer had buffered and not yet written lands in the copy then, and the parent's own in the
  // parent's. The parent's folder is left to the parent. Throws when a copy cannot be made.
  void move_after_fork(const std::filesystem::path& final_dir, bool force);

 private:
  // Checks final_ (exists without force_), then makes partial_ beside it, named after this process.
  void make_partial();
  std::filesystem::path final_, partial_;
  bool force_ = false;
};

// Removes the folders `.NAME.partial-PID` in `parent` whose owner PID is dead.
void remove_stale_partials(const std::filesystem::path& parent);

}  // namespace hil::harness
