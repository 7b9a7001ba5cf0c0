// The campaign folder on disk (docs/campaigns.md): an advisory lock held for the campaign's life, and
// writes checked at every step (write, fdatasync, close, rename) that never leave a torn file under its
// final name. Private to hil_campaign.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace hil::harness {

// The lock file in a campaign folder: kept by --force, never removed (an unlink races with the next locker).
inline constexpr const char* kLockFileName = "campaign.lock";

// flock(LOCK_EX | LOCK_NB) of <dir>/campaign.lock, which then holds our PID; released when destroyed.
class FolderLock {
 public:
  // Takes the lock; throws UsageError naming the folder and the holder's PID when another process has it.
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  // The PID in <dir>/campaign.lock (0: unknown) when another process holds the lock now; nothing otherwise.
  static std::optional<pid_t> holder(const std::filesystem::path& dir);
  // The refusal for a folder that `pid` holds.
  static std::string in_use(const std::filesystem::path& dir, pid_t pid);

 private:
  int fd_ = -1;
};

// Writes `bytes` as `file`: staged beside it, fdatasync'd, renamed; throws std::runtime_error naming `file`.
void write_durably(const std::filesystem::path& file, const std::string& bytes);

// Runs `write` on a staging path beside `file`, then syncs and renames it to `file`; on any failure removes
// the staging file and throws std::runtime_error naming `file`.
void write_staged(const std::filesystem::path& file, const std::function<void(const std::filesystem::path&)>& write);

// Removes what a killed campaign left staged in `dir` (the names write_staged uses).
void remove_staging_files(const std::filesystem::path& dir);

}  // namespace hil::harness
