// A long run's streams that the analysis reads again after the loop (the truth at its 1-kHz rate) kept
// on disk instead of in memory: fixed-width records of doubles appended to a scratch file that has no
// name (unlinked at once: nothing is left behind, even after SIGKILL), read back through a small block
// cache. Memory is O(block), whatever the run's duration; the page cache, not the process, holds the data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace hil::harness {

class SpillFile {
 public:
  // `doubles_per_record` values per record; the file is created in `dir` (the system's temporary folder
  // when empty). Throws std::runtime_error naming the folder when it cannot.
  explicit SpillFile(size_t doubles_per_record, const std::filesystem::path& dir = {});
  ~SpillFile();
  SpillFile(SpillFile&& other) noexcept;
  SpillFile& operator=(SpillFile&& other) noexcept;
  SpillFile(const SpillFile&) = delete;
  SpillFile& operator=(const SpillFile&) = delete;

  // Appends one record (record.size() == doubles_per_record). Throws std::runtime_error when the write
  // fails (disk full): the first lost byte, not the end of the run, reports it.
  void append(std::span<const double> record);
  size_t size() const { return records_; }
  size_t doubles_per_record() const { return width_; }

  // Record i (< size()), valid until the next call on this object. Reading flushes what was appended.
  const double* at(size_t i) const;
  // The first record, from `hint` on, whose column `column` exceeds `value` (size() when none): the
  // same index as std::upper_bound over that column, which must not decrease. Found by galloping from
  // `hint`, so that a sequence of nearby queries reads each block once.
  size_t upper_bound(double value, size_t column, size_t hint) const;

 private:
  void flush() const;
  void load(size_t block) const;
  int fd_ = -1;
  size_t width_ = 0, records_ = 0;
  mutable std::vector<double> pending_;   // appended, not yet written
  mutable size_t pending_first_ = 0;      // index of pending_'s first record
  mutable std::vector<double> cache_;     // one block read back
  mutable size_t cached_block_ = SIZE_MAX;
};

}  // namespace hil::harness
