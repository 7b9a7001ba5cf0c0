#include "hil/report/output_folder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#include "hil/transport/link.hpp"

namespace hil::harness {

void remove_stale_partials(const std::filesystem::path& parent) {
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(parent, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const auto mark = name.rfind(".partial-");
    if (name.empty() || name[0] != '.' || mark == std::string::npos || mark == 0) continue;
    const std::string digits = name.substr(mark + 9);
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    if (!it->is_directory(ec) || it->is_symlink(ec)) continue;
    if (!hil::transport::process_is_gone(std::stol(digits))) continue;
    std::error_code ignored;
    std::filesystem::remove_all(it->path(), ignored);
  }
}

OutputFolder::OutputFolder(const std::filesystem::path& final_dir, bool force) : final_(final_dir), force_(force) {
  if (final_.empty()) return;
  make_partial();
}

void OutputFolder::make_partial() {
  if (std::filesystem::exists(final_) && !force_) {
    throw std::invalid_argument("output folder " + final_.string() + " exists: choose another --out or pass --force");
  }
  const auto parent = final_.has_parent_path() ? final_.parent_path() : std::filesystem::path(".");
  std::filesystem::create_directories(parent);
  remove_stale_partials(parent);
  partial_ = parent / ("." + final_.filename().string() + ".partial-" + std::to_string(::getpid()));
  std::filesystem::remove_all(partial_);
  std::filesystem::create_directories(partial_);
}

OutputFolder::~OutputFolder() {
  if (partial_.empty()) return;
  std::error_code ignored;
  std::filesystem::remove_all(partial_, ignored);
}

void OutputFolder::commit() {
  if (partial_.empty()) return;
  if (force_) std::filesystem::remove_all(final_);
  std::filesystem::rename(partial_, final_);
  partial_.clear();
}

namespace {

// The descriptors of this process open on a file under `dir`, each with the file's path relative to it.
std::vector<std::pair<int, std::filesystem::path>> descriptors_under(const std::filesystem::path& dir) {
  const auto root = std::filesystem::canonical(dir);
  std::vector<std::pair<int, std::filesystem::path>> found;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const auto target = std::filesystem::read_symlink(entry.path(), ec);
    if (ec) continue;  // the listing's own descriptor, closed by now
    const auto relative = target.lexically_relative(root);
    if (relative.empty() || *relative.begin() == "..") continue;
    found.emplace_back(std::stoi(entry.path().filename().string()), relative);
  }
  return found;
}

[[noreturn]] void fail_on(const std::string& step, const std::filesystem::path& file) {
  throw std::runtime_error(step + " " + file.string() + " failed: " + std::strerror(errno));
}

}  // namespace

void OutputFolder::move_after_fork(const std::filesystem::path& final_dir, bool force) {
  if (partial_.empty()) throw std::logic_error("OutputFolder::move_after_fork: the folder writes nothing");
  const std::filesystem::path parents = partial_;
  const auto open_files = descriptors_under(parents);
  partial_.clear();  // the parent's, never removed here, even if what follows fails
  final_ = final_dir;
  force_ = force;
  make_partial();
  std::filesystem::copy(parents, partial_, std::filesystem::copy_options::recursive);
  for (const auto& [fd, relative] : open_files) {
    const auto copy_path = partial_ / relative;
    const int flags = ::fcntl(fd, F_GETFL);
    const int fd_flags = ::fcntl(fd, F_GETFD);
    const off_t offset = ::lseek(fd, 0, SEEK_CUR);
    if (flags < 0 || fd_flags < 0 || offset < 0) fail_on("reading the descriptor of", parents / relative);
    const int copy = ::open(copy_path.c_str(), (flags & (O_ACCMODE | O_APPEND)) | O_CLOEXEC);
    if (copy < 0) fail_on("opening", copy_path);
    if (::lseek(copy, offset, SEEK_SET) != offset || ::dup2(copy, fd) < 0 || ::fcntl(fd, F_SETFD, fd_flags) < 0) {
      fail_on("putting in place", copy_path);
    }
    ::close(copy);
  }
}

}  // namespace hil::harness
