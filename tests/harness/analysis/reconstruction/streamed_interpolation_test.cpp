#include "hil/reconstruction/streamed_interpolation.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <deque>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "hil/reconstruction/reconstruction.hpp"
#include "hil/reconstruction/sample_interpolation.hpp"

namespace hil::reconstruction {
namespace {

// A store kept in blocks of a few records, whose at() says which record it was last asked for: it stands
// for a scratch file (where a record's pointer does not outlive the next call).
class BlockStore : public RecordStore {
 public:
  explicit BlockStore(std::size_t width) : width_(width) {}
  void append(std::span<const double> r) override {
    if (values_.empty() || values_.back().size() == kBlock * width_) values_.emplace_back();
    values_.back().insert(values_.back().end(), r.begin(), r.end());
    ++size_;
  }
  std::size_t size() const override { return size_; }
  const double* at(std::size_t i) const override {
    const auto& block = values_[i / kBlock];
    scratch_.assign(block.begin() + (i % kBlock) * width_, block.begin() + (i % kBlock + 1) * width_);
    return scratch_.data();
  }

 private:
  static constexpr std::size_t kBlock = 5;
  std::size_t width_, size_ = 0;
  std::deque<std::vector<double>> values_;
  mutable std::vector<double> scratch_;
};

RecordStoreFactory block_stores() {
  return [](std::size_t width) -> std::unique_ptr<RecordStore> { return std::make_unique<BlockStore>(width); };
}

bool same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (int i = 0; i < 3; ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

struct Signals {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> omega, force;
};

// Uneven instants and noisy values, as a decoded record has.
Signals random_signals(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(0.2e-3, 9.8e-3), value(-3, 3);
  Signals s;
  double t = -0.0161;
  for (std::size_t i = 0; i < n; ++i) {
    t += jitter(rng);
    s.t.push_back(t);
    s.omega.emplace_back(std::sin(3 * t) + 1e-3 * value(rng), value(rng), 1e-9 * value(rng));
    s.force.emplace_back(value(rng), 9.80665 + value(rng), std::cos(t));
  }
  return s;
}

// The streamed interpolant gives SampleInterpolant's values to the bit, for every kind and length, in
// any query order, whatever store holds the record.
TEST(StreamedInterpolation, SameBitsAsSampleInterpolant) {
  for (const Interpolation kind : {Interpolation::cubic_spline, Interpolation::linear, Interpolation::zero_order_hold}) {
    for (const std::size_t n : {1u, 2u, 3u, 4u, 5u, 6u, 37u, 5000u}) {
      const Signals s = random_signals(n, static_cast<unsigned>(n) * 7 + static_cast<unsigned>(kind));
      const SampleInterpolant omega(s.t, s.omega, kind), force(s.t, s.force, kind);
      for (const bool blocks : {false, true}) {
        StreamedRecordInterpolant streamed(kind, blocks ? block_stores() : RecordStoreFactory());
        for (std::size_t i = 0; i < n; ++i) streamed.append(s.t[i], s.omega[i], s.force[i]);
        ASSERT_TRUE(streamed.finish());
        ASSERT_EQ(streamed.size(), n);
        std::vector<double> queries;
        const double span = s.t.back() - s.t.front();
        for (std::size_t i = 0; i < 4000; ++i) queries.push_back(s.t.front() - 0.01 + (span + 0.02) * i / 3999.0);
        for (double t : s.t) queries.push_back(t);  // at the knots
        std::mt19937_64 rng(n);
        std::uniform_real_distribution<double> anywhere(s.t.front() - 0.01, s.t.back() + 0.01);
        for (int i = 0; i < 2000; ++i) queries.push_back(anywhere(rng));  // out of order
        for (double t : queries) {
          ASSERT_TRUE(same_bits(streamed.angular_velocity_at(t), omega.at(t)))
              << "kind " << static_cast<int>(kind) << ", n " << n << ", t " << t;
          ASSERT_TRUE(same_bits(streamed.specific_force_at(t), force.at(t)))
              << "kind " << static_cast<int>(kind) << ", n " << n << ", t " << t;
        }
        for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(streamed.t_s(i), s.t[i]);
        EXPECT_EQ(streamed.upper_bound(s.t.front()), 1u);
        EXPECT_EQ(streamed.upper_bound(s.t.front() - 1), 0u);
        EXPECT_EQ(streamed.upper_bound(s.t.back()), n);
        for (int i = 0; i < 50; ++i) {
          const double t = anywhere(rng);
          EXPECT_EQ(streamed.upper_bound(t),
                    static_cast<std::size_t>(std::upper_bound(s.t.begin(), s.t.end(), t) - s.t.begin()));
        }
      }
    }
  }
}

// The reconstruction from a record in a store of blocks gives the poses of the record held in vectors.
TEST(StreamedInterpolation, ReconstructionFromAStoreIsTheSame) {
  const Signals s = random_signals(400, 3);
  ImuRecord record{s.t, s.omega, s.force};
  for (auto& f : record.specific_force_m_s2) f = Eigen::Vector3d(0.1 * f.x(), 0.1 * f.y(), 9.80665);
  InitialState initial;
  initial.t_s = s.t.front();
  const Trajectory held = reconstruct(record, initial);
  StreamedRecordInterpolant streamed(Interpolation::cubic_spline, block_stores());
  for (std::size_t i = 0; i < record.t_s.size(); ++i) {
    streamed.append(record.t_s[i], record.angular_velocity_rad_s[i], record.specific_force_m_s2[i]);
  }
  ASSERT_TRUE(streamed.finish());
  std::size_t k = 0;
  reconstruct(streamed, initial, {}, [&](const PoseSample& p) {
    ASSERT_LT(k, held.samples.size());
    EXPECT_TRUE(same_bits(p.position_m, held.samples[k].position_m)) << k;
    EXPECT_TRUE(same_bits(p.orientation.col(0), held.samples[k].orientation.col(0))) << k;
    ++k;
  });
  EXPECT_EQ(k, held.samples.size());
}

TEST(StreamedInterpolation, StopsWhenAskedAndRejectsBadInput) {
  StreamedRecordInterpolant stopped(Interpolation::cubic_spline);
  const Signals s = random_signals(10, 1);
  for (std::size_t i = 0; i < 10; ++i) stopped.append(s.t[i], s.omega[i], s.force[i]);
  EXPECT_FALSE(stopped.finish([] { return true; }));

  StreamedRecordInterpolant empty(Interpolation::linear);
  EXPECT_THROW(empty.finish(), std::invalid_argument);
  StreamedRecordInterpolant bad(Interpolation::linear);
  bad.append(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_THROW(bad.append(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(bad.append(1, Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::Zero()), std::invalid_argument);
  bad.append(1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_THROW(bad.angular_velocity_at(0.5), std::logic_error);  // before finish()
}

}  // namespace
}  // namespace hil::reconstruction
