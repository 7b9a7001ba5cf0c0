#include "hil/report/output_folder.hpp"

#include <unistd.h>

#include <stdexcept>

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
  if (std::filesystem::exists(final_) && !force) {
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

}  // namespace hil::harness
