// The campaign folder's advisory lock, held for the campaign's life (docs/campaigns.md); its files are
// written with hil/report/file_io.hpp. Private to hil_campaign.
#pragma once

#include <sys/types.h>

#include <filesystem>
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

}  // namespace hil::harness
