#include "hil/reconstruction/streamed_interpolation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::reconstruction {
namespace {

class MemoryStore : public RecordStore {
 public:
  explicit MemoryStore(std::size_t width) : width_(width) {}
  void append(std::span<const double> record) override {
    if (record.size() != width_) throw std::invalid_argument("record store: record of the wrong width");
    values_.insert(values_.end(), record.begin(), record.end());
  }
  std::size_t size() const override { return values_.size() / width_; }
  const double* at(std::size_t i) const override { return values_.data() + i * width_; }

 private:
  std::size_t width_;
  std::vector<double> values_;
};

// Record widths: a sample (t, ω, a′), an eliminated row (diagonal, ω and a′ right-hand sides), the slopes.
constexpr std::size_t kSampleWidth = 7, kRowWidth = 7, kSlopeWidth = 6;
// How often the passes over the record poll the stop request.
constexpr std::size_t kPollEvery = 4096;

struct Sample {
  double t = 0;
  Eigen::Vector3d y[2];  // ω, a′
};

Sample read_sample(const RecordStore& store, std::size_t i) {
  const double* r = store.at(i);
  return {r[0], {Eigen::Vector3d(r[1], r[2], r[3]), Eigen::Vector3d(r[4], r[5], r[6])}};
}

}  // namespace

std::unique_ptr<RecordStore> make_memory_store(std::size_t doubles_per_record) {
  return std::make_unique<MemoryStore>(doubles_per_record);
}

StreamedRecordInterpolant::StreamedRecordInterpolant(Interpolation kind, RecordStoreFactory stores)
    : kind_(kind), factory_(stores ? std::move(stores) : RecordStoreFactory(make_memory_store)) {
  samples_ = factory_(kSampleWidth);
}

void StreamedRecordInterpolant::append(double t_s, const Eigen::Vector3d& omega, const Eigen::Vector3d& force) {
  if (finished_) throw std::logic_error("interpolation: sample appended after finish()");
  const std::size_t i = samples_->size();
  if (!std::isfinite(t_s) || !omega.allFinite() || !force.allFinite()) {
    throw std::invalid_argument("interpolation: sample " + std::to_string(i) + " is not finite");
  }
  if (i > 0 && !(t_s > t_last_)) {
    throw std::invalid_argument("interpolation: sample times must increase (sample " + std::to_string(i) + ")");
  }
  const double record[kSampleWidth] = {t_s, omega.x(), omega.y(), omega.z(), force.x(), force.y(), force.z()};
  samples_->append(record);
  if (i == 0) {
    t_first_ = t_s;
    omega_first_ = omega;
    force_first_ = force;
  }
  t_last_ = t_s;
  omega_last_ = omega;
  force_last_ = force;
}

bool StreamedRecordInterpolant::finish(const std::function<bool()>& stop_requested) {
  const std::size_t n = samples_->size();
  if (n == 0) throw std::invalid_argument("interpolation: no samples");
  finished_ = true;
  if (kind_ == Interpolation::cubic_spline && n < 4) kind_ = Interpolation::linear;
  if (kind_ != Interpolation::cubic_spline) return true;
  auto stop = [&](std::size_t i) { return i % kPollEvery == 0 && stop_requested && stop_requested(); };

  // The not-a-knot system of SampleInterpolant (sample_interpolation.cpp), row by row in time order: the
  // samples i − 2 … i + 1 in a ring, each row formed and eliminated against the previous one at once.
  std::array<Sample, 4> ring;
  std::size_t loaded = 0;  // samples [0, loaded) have been read into the ring
  auto x = [&](std::size_t i) -> const Sample& {
    while (loaded <= i) {
      ring[loaded % 4] = read_sample(*samples_, loaded);
      ++loaded;
    }
    return ring[i % 4];
  };
  const auto h = [&](std::size_t i) { return x(i + 1).t - x(i).t; };
  const auto delta = [&](std::size_t i, int s) -> Eigen::Vector3d { return (x(i + 1).y[s] - x(i).y[s]) / h(i); };
  eliminated_ = factory_(kRowWidth);
  double diag_previous = 0;
  Eigen::Vector3d rhs_previous[2];
  for (std::size_t i = 0; i < n; ++i) {
    if (stop(i)) return false;
    double diag = 0;
    Eigen::Vector3d rhs[2];
    if (i == 0) {
      diag = h(1);
      const double upper0 = h(0) + h(1);
      for (int s = 0; s < 2; ++s) rhs[s] = ((h(0) + 2.0 * upper0) * h(1) * delta(0, s) + h(0) * h(0) * delta(1, s)) / upper0;
    } else if (i + 1 < n) {
      diag = 2.0 * (h(i - 1) + h(i));
      for (int s = 0; s < 2; ++s) rhs[s] = 3.0 * (h(i) * delta(i - 1, s) + h(i - 1) * delta(i, s));
    } else {
      diag = h(n - 3);
      const double end_sum = h(n - 2) + h(n - 3);
      for (int s = 0; s < 2; ++s) {
        rhs[s] = (h(n - 2) * h(n - 2) * delta(n - 3, s) + (2.0 * end_sum + h(n - 2)) * h(n - 3) * delta(n - 2, s)) / end_sum;
      }
    }
    if (i > 0) {
      const double lower = i + 1 == n ? h(n - 2) + h(n - 3) : h(i);
      const double upper_previous = i - 1 == 0 ? h(0) + h(1) : h(i - 2);
      const double m = lower / diag_previous;
      diag -= m * upper_previous;
      for (int s = 0; s < 2; ++s) rhs[s] -= m * rhs_previous[s];
    }
    const double row[kRowWidth] = {diag, rhs[0].x(), rhs[0].y(), rhs[0].z(), rhs[1].x(), rhs[1].y(), rhs[1].z()};
    eliminated_->append(row);
    diag_previous = diag;
    rhs_previous[0] = rhs[0];
    rhs_previous[1] = rhs[1];
  }

  // Back substitution from the last row, the slopes appended in that order.
  slopes_ = factory_(kSlopeWidth);
  const double t0 = read_sample(*samples_, 0).t, t1 = read_sample(*samples_, 1).t, t2 = read_sample(*samples_, 2).t;
  Eigen::Vector3d slope_next[2];
  double t_i = read_sample(*samples_, n - 1).t;
  for (std::size_t i = n; i-- > 0;) {
    if (stop(i)) return false;
    const double* row = eliminated_->at(i);
    const double diag = row[0];
    const Eigen::Vector3d rhs[2] = {Eigen::Vector3d(row[1], row[2], row[3]), Eigen::Vector3d(row[4], row[5], row[6])};
    const double t_before = i > 0 ? read_sample(*samples_, i - 1).t : 0.0;
    Eigen::Vector3d slope[2];
    for (int s = 0; s < 2; ++s) {
      if (i + 1 == n) {
        slope[s] = rhs[s] / diag;
      } else {
        const double upper = i == 0 ? (t1 - t0) + (t2 - t1) : t_i - t_before;
        slope[s] = (rhs[s] - upper * slope_next[s]) / diag;
      }
    }
    const double record[kSlopeWidth] = {slope[0].x(), slope[0].y(), slope[0].z(), slope[1].x(), slope[1].y(), slope[1].z()};
    slopes_->append(record);
    slope_next[0] = slope[0];
    slope_next[1] = slope[1];
    t_i = t_before;
  }
  eliminated_.reset();  // its scratch space goes at once
  return true;
}

std::size_t StreamedRecordInterpolant::size() const { return samples_->size(); }

double StreamedRecordInterpolant::t_s(std::size_t i) const { return samples_->at(i)[0]; }

std::size_t StreamedRecordInterpolant::upper_bound(double t_s) const { return upper_bound_from(t_s, 0); }

std::size_t StreamedRecordInterpolant::upper_bound_from(double t_s, std::size_t hint) const {
  const std::size_t n = samples_->size();
  const auto key = [&](std::size_t i) { return samples_->at(i)[0]; };
  hint = std::min(hint, n);
  // Bracket [lo, hi) with key(lo − 1) <= t (or lo == 0) and key(hi) > t (or hi == n), then bisect.
  std::size_t lo = 0, hi = n;
  if (hint < n && key(hint) <= t_s) {
    lo = hint + 1;
    for (std::size_t step = 1;; step *= 2) {
      hi = lo + step - 1;
      if (hi >= n) {
        hi = n;
        break;
      }
      if (key(hi) > t_s) break;
      lo = hi + 1;
    }
  } else {
    hi = hint;
    for (std::size_t step = 1; hi > 0; step *= 2) {
      const std::size_t candidate = hi >= step ? hi - step : 0;
      if (key(candidate) <= t_s) {
        lo = candidate + 1;
        break;
      }
      hi = candidate;
    }
  }
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (key(mid) <= t_s) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

void StreamedRecordInterpolant::load_knot(std::size_t i, Knot& k) const {
  const double* r = samples_->at(i);
  k.t_s = r[0];
  k.omega = Eigen::Vector3d(r[1], r[2], r[3]);
  k.force = Eigen::Vector3d(r[4], r[5], r[6]);
  if (kind_ == Interpolation::cubic_spline) {
    const double* s = slopes_->at(samples_->size() - 1 - i);
    k.omega_slope = Eigen::Vector3d(s[0], s[1], s[2]);
    k.force_slope = Eigen::Vector3d(s[3], s[4], s[5]);
  } else {
    k.omega_slope = k.force_slope = Eigen::Vector3d::Zero();
  }
}

void StreamedRecordInterpolant::load_window(std::size_t first) const {
  const std::size_t n = samples_->size();
  window_first_ = first;
  for (std::size_t k = 0; k < 3; ++k) {
    if (first + k < n) load_knot(first + k, window_[k]);
    else window_[k].t_s = std::numeric_limits<double>::infinity();  // past the last knot: never inside
  }
}

const StreamedRecordInterpolant::Knot* StreamedRecordInterpolant::interval_of(double t_s) const {
  if (!finished_) throw std::logic_error("interpolation: evaluated before finish()");
  const std::size_t n = samples_->size();
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  if (window_first_ != none) {
    if (window_[0].t_s <= t_s && t_s < window_[1].t_s) return &window_[0];
    if (window_[1].t_s <= t_s && t_s < window_[2].t_s) return &window_[1];
    // The interval after the window's: one knot to read.
    if (window_[2].t_s <= t_s && window_first_ + 3 < n) {
      window_[0] = window_[1];
      window_[1] = window_[2];
      load_knot(window_first_ + 3, window_[2]);
      ++window_first_;
      if (t_s < window_[2].t_s) return &window_[1];
    }
  }
  // Anywhere else: the interval i with t_i <= t < t_{i+1}, the window starting one knot before it.
  const std::size_t after = upper_bound_from(t_s, window_first_ == none ? 0 : window_first_);
  const std::size_t i = std::min(after == 0 ? 0 : after - 1, n - 2);
  load_window(i == 0 ? 0 : i - 1);
  return i == 0 ? &window_[0] : &window_[1];
}

Eigen::Vector3d StreamedRecordInterpolant::angular_velocity_at(double t_s) const {
  if (size() == 1 || t_s <= t_first_) return omega_first_;
  if (t_s >= t_last_) return omega_last_;
  const Knot* k = interval_of(t_s);
  return interpolate_in_interval(kind_, k[0].t_s, k[1].t_s, k[0].omega, k[1].omega, k[0].omega_slope, k[1].omega_slope, t_s);
}

Eigen::Vector3d StreamedRecordInterpolant::specific_force_at(double t_s) const {
  if (size() == 1 || t_s <= t_first_) return force_first_;
  if (t_s >= t_last_) return force_last_;
  const Knot* k = interval_of(t_s);
  return interpolate_in_interval(kind_, k[0].t_s, k[1].t_s, k[0].force, k[1].force, k[0].force_slope, k[1].force_slope, t_s);
}

}  // namespace hil::reconstruction
