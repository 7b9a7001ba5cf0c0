// The messages between a run and a branch it forked (docs/fault-injection.md, "Prefix reuse"), over a
// pair of pipes: records of one kind byte, a 4-byte little-endian length and that many bytes. Private
// to hil_run.
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace hil::harness {

struct BranchRecord {
  char kind = 0;      // 'F' a node's Fork, 'P' its clone's pid, 'R' the branch's report, 'E' an error
  std::string bytes;
};

// Writes one record whole; false when the reader is gone (EPIPE) or the write failed.
bool write_branch_record(int fd, char kind, const std::string& bytes);

// The next record, waiting at most until `deadline`; nullopt at the end of the pipe (the writer ended).
// Throws std::runtime_error when the deadline passes, a read fails or a record is cut short.
std::optional<BranchRecord> read_branch_record(int fd, std::chrono::steady_clock::time_point deadline);

// Both ends of a pipe, closed with the object unless taken.
struct Pipe {
  Pipe();
  ~Pipe();
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
  void close_read();
  void close_write();
  int read = -1, write = -1;
};

}  // namespace hil::harness
