#include "hil/report/file_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace hil::harness {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& step, const fs::path& file, int error) {
  throw std::runtime_error(step + " " + file.string() + " failed: " + std::strerror(error));
}

void write_all(const fs::path& file, const std::string& bytes) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("creating", file, errno);
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      fail("writing", file, error);
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) fail("closing", file, errno);
}

// The data on disk before the rename makes it visible, and the rename on disk before we go on.
void sync_and_rename(const fs::path& staged, const fs::path& file) {
  const int fd = ::open(staged.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("opening", staged, errno);
  if (::fdatasync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    fail("syncing", file, error);
  }
  if (::close(fd) != 0) fail("closing", file, errno);
  if (::rename(staged.c_str(), file.c_str()) != 0) fail("renaming into", file, errno);
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) fail("opening the folder of", file, errno);
  const int synced = ::fsync(dir_fd), error = errno;
  ::close(dir_fd);
  if (synced != 0) fail("syncing the folder of", file, error);
}

}  // namespace

void write_file_atomically(const fs::path& file, const std::string& bytes) {
  write_staged(file, [&](const fs::path& staged) { write_all(staged, bytes); });
}

// name.partial.ext beside the file: a tool that goes by the extension (rsvg-convert) still can.
fs::path staging_name(const fs::path& file) {
  return file.parent_path() / (file.stem().string() + ".partial" + file.extension().string());
}

void write_staged(const fs::path& file, const std::function<void(const fs::path&)>& write) {
  const fs::path staged = staging_name(file);
  try {
    write(staged);
    sync_and_rename(staged, file);
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove(staged, ignored);
    const std::string what = e.what();
    // Our own steps name the file already; the report library's name the staging file.
    if (what.find(file.string()) != std::string::npos) throw;
    throw std::runtime_error("writing " + file.string() + " failed: " + what);
  }
}

void remove_staging_files(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".partial.") != std::string::npos || name.ends_with(".partial")) fs::remove(entry.path());
  }
}

}  // namespace hil::harness
