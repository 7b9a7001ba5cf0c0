// The record's ω and a′ between samples, for a record of any length: the samples are appended one by one
// to a RecordStore (memory, or a scratch file that the harness supplies), and the not-a-knot spline's
// tridiagonal system is solved by the Thomas algorithm in two passes over stores, the forward
// elimination in time order and the back substitution in reverse. Nothing of the record is held in
// memory beyond a store's block, whatever its duration.
//
// It is SampleInterpolant's arithmetic, operation for operation and in the same order (the same bands, the
// same right-hand sides, the same elimination, the same Hermite evaluation), so the values are the same bits
// (`streamed_interpolation_test`): only where the numbers live differs.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <span>

#include <Eigen/Dense>

#include "hil/reconstruction/sample_interpolation.hpp"

namespace hil::reconstruction {

// Fixed-width records of doubles, appended in order and read back by index in any order.
class RecordStore {
 public:
  virtual ~RecordStore() = default;
  // Appends one record of the store's width.
  virtual void append(std::span<const double> record) = 0;
  virtual std::size_t size() const = 0;
  // Record i (< size()); the pointer is valid until the next call on the store.
  virtual const double* at(std::size_t i) const = 0;
};

// Makes an empty store whose records have `doubles_per_record` values.
using RecordStoreFactory = std::function<std::unique_ptr<RecordStore>(std::size_t doubles_per_record)>;

// A store in memory (a vector of doubles).
std::unique_ptr<RecordStore> make_memory_store(std::size_t doubles_per_record);

// ω(t) and a′(t) of one record, built by append() then finish(), then evaluated.
class StreamedRecordInterpolant {
 public:
  // `stores` makes the three stores (samples, eliminated system, slopes); empty: in memory.
  explicit StreamedRecordInterpolant(Interpolation kind, RecordStoreFactory stores = {});

  // Appends the next sample. Throws std::invalid_argument (as SampleInterpolant does) when a value is not
  // finite or the time does not increase.
  void append(double t_s, const Eigen::Vector3d& angular_velocity_rad_s, const Eigen::Vector3d& specific_force_m_s2);
  // Solves for the knot slopes (cubic spline with 4 samples or more; fewer fall back to linear).
  // `stop_requested` (may be empty) is polled every few thousand samples; when it returns true, finish
  // returns false and the interpolant is unusable. Throws std::invalid_argument when there is no sample.
  bool finish(const std::function<bool()>& stop_requested = {});

  std::size_t size() const;
  double t_s(std::size_t i) const;
  double t_first_s() const { return t_first_; }
  double t_last_s() const { return t_last_; }
  // The first sample index whose time exceeds t_s (size() when none), as std::upper_bound.
  std::size_t upper_bound(double t_s) const;

  // The values at t; outside [t_first, t_last] the end values are held, as SampleInterpolant::at.
  Eigen::Vector3d angular_velocity_at(double t_s) const;
  Eigen::Vector3d specific_force_at(double t_s) const;

 private:
  struct Knot {
    double t_s = 0;
    Eigen::Vector3d omega, force, omega_slope, force_slope;
  };
  // The knots i and i + 1 of the interval with t_i <= t < t_{i+1} (callers clamp t to [t_first, t_last)).
  const Knot* interval_of(double t_s) const;
  void load_window(std::size_t first) const;
  void load_knot(std::size_t i, Knot& knot) const;
  // The first index from `hint` on, or before it, whose time exceeds t_s, by galloping from `hint`.
  std::size_t upper_bound_from(double t_s, std::size_t hint) const;

  Interpolation kind_;
  std::unique_ptr<RecordStore> samples_;     // t, ω, a′
  std::unique_ptr<RecordStore> eliminated_;  // the eliminated diagonal and right-hand sides, in time order
  std::unique_ptr<RecordStore> slopes_;      // ω′, a′′ at the knots, last knot first (back substitution's order)
  RecordStoreFactory factory_;
  bool finished_ = false;
  double t_first_ = 0, t_last_ = 0;
  Eigen::Vector3d omega_first_, omega_last_, force_first_, force_last_;

  // Three consecutive knots from window_first_ (two intervals: integrators ask for nearby instants, and
  // the solver's evaluation at a sample instant is followed by the quadrature of the step before it).
  mutable Knot window_[3];
  mutable std::size_t window_first_ = static_cast<std::size_t>(-1);
};

}  // namespace hil::reconstruction
