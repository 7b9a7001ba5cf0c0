#include "hil/report/spill_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace hil::harness {
namespace {

constexpr size_t kRecordsPerBlock = 4096;

}  // namespace

SpillFile::SpillFile(size_t doubles_per_record, const std::filesystem::path& dir) : width_(doubles_per_record) {
  if (width_ == 0) throw std::invalid_argument("spill file: a record needs at least one value");
  const auto folder = dir.empty() ? std::filesystem::temp_directory_path() : dir;
  std::string name = (folder / "hil-spill-XXXXXX").string();
  fd_ = ::mkstemp(name.data());
  if (fd_ < 0) throw std::runtime_error("cannot create a scratch file in " + folder.string() + ": " + std::strerror(errno));
  ::unlink(name.c_str());
  pending_.reserve(kRecordsPerBlock * width_);
}

SpillFile::~SpillFile() {
  if (fd_ >= 0) ::close(fd_);
}

SpillFile::SpillFile(SpillFile&& other) noexcept { *this = std::move(other); }

SpillFile& SpillFile::operator=(SpillFile&& other) noexcept {
  if (this == &other) return *this;
  if (fd_ >= 0) ::close(fd_);
  fd_ = std::exchange(other.fd_, -1);
  width_ = other.width_;
  records_ = std::exchange(other.records_, 0);
  pending_ = std::move(other.pending_);
  pending_first_ = other.pending_first_;
  cache_ = std::move(other.cache_);
  cached_block_ = std::exchange(other.cached_block_, SIZE_MAX);
  return *this;
}

void SpillFile::append(std::span<const double> record) {
  if (record.size() != width_) throw std::invalid_argument("spill file: record of the wrong width");
  pending_.insert(pending_.end(), record.begin(), record.end());
  ++records_;
  if (pending_.size() >= kRecordsPerBlock * width_) flush();
}

void SpillFile::flush() const {
  if (pending_.empty()) return;
  const auto* bytes = reinterpret_cast<const char*>(pending_.data());
  size_t left = pending_.size() * sizeof(double);
  off_t offset = static_cast<off_t>(pending_first_ * width_ * sizeof(double));
  while (left > 0) {
    const ssize_t n = ::pwrite(fd_, bytes, left, offset);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error(std::string("writing a scratch file failed (disk full?): ") + std::strerror(errno));
    bytes += n;
    left -= static_cast<size_t>(n);
    offset += n;
  }
  pending_first_ += pending_.size() / width_;
  pending_.clear();
  // A block read back before these records existed is stale.
  cached_block_ = SIZE_MAX;
}

void SpillFile::load(size_t block) const {
  if (block == cached_block_) return;
  flush();
  const size_t first = block * kRecordsPerBlock;
  const size_t count = std::min(kRecordsPerBlock, records_ - first);
  cache_.resize(count * width_);
  auto* bytes = reinterpret_cast<char*>(cache_.data());
  size_t left = cache_.size() * sizeof(double);
  off_t offset = static_cast<off_t>(first * width_ * sizeof(double));
  while (left > 0) {
    const ssize_t n = ::pread(fd_, bytes, left, offset);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error(std::string("reading a scratch file failed: ") + (n == 0 ? "short file" : std::strerror(errno)));
    bytes += n;
    left -= static_cast<size_t>(n);
    offset += n;
  }
  cached_block_ = block;
}

const double* SpillFile::at(size_t i) const {
  if (i >= records_) throw std::out_of_range("spill file: record " + std::to_string(i) + " of " + std::to_string(records_));
  load(i / kRecordsPerBlock);
  return cache_.data() + (i % kRecordsPerBlock) * width_;
}

size_t SpillFile::upper_bound(double value, size_t column, size_t hint) const {
  const size_t n = records_;
  if (n == 0) return 0;
  auto key = [&](size_t i) { return at(i)[column]; };
  hint = std::min(hint, n);
  // Bracket [lo, hi): key(lo - 1) <= value (or lo == 0) and key(hi) > value (or hi == n).
  size_t lo = hint, hi = hint;
  if (hint < n && key(hint) <= value) {
    size_t step = 1;
    lo = hint + 1;
    hi = lo;
    while (hi < n && key(hi) <= value) {
      lo = hi + 1;
      hi = std::min(n, hi + step);
      step *= 2;
    }
  } else {
    size_t step = 1;
    hi = hint;
    lo = hint;
    while (lo > 0 && key(lo - 1) > value) {
      hi = lo - 1;
      lo = lo - 1 >= step ? lo - 1 - step + 1 : 0;
      step *= 2;
    }
  }
  // Binary search in [lo, hi) for the first key > value.
  while (lo < hi) {
    const size_t mid = lo + (hi - lo) / 2;
    if (key(mid) <= value) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

}  // namespace hil::harness
