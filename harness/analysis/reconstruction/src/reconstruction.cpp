#include "hil/reconstruction/reconstruction.hpp"
#include "hil/reconstruction/serial_vector_ops.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace hil::reconstruction {
namespace {

void check(int code, const char* call) {
  if (code < 0) {
    throw std::runtime_error(std::string("reconstruction: SUNDIALS ") + call + " failed with code " +
                             std::to_string(code));
  }
}
template <typename T>
T check_created(T p, const char* call) {
  if (p == nullptr) throw std::runtime_error(std::string("reconstruction: SUNDIALS ") + call + " returned null");
  return p;
}
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct SolverDeleter {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using SolverPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, SolverDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

// R is stored row-major in the 9-vector.
Eigen::Matrix3d to_matrix(const sunrealtype* y) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(y);
}
void from_matrix(const Eigen::Matrix3d& r, sunrealtype* y) {
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(y);
  out = r;
}
Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

int orientation_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  const auto* record = static_cast<const StreamedRecordInterpolant*>(user_data);
  const Eigen::Matrix3d r = to_matrix(N_VGetArrayPointer(y));
  from_matrix(r * skew(record->angular_velocity_at(t)), N_VGetArrayPointer(ydot));
  return 0;
}

void validate(const ImuRecord& record) {
  const std::size_t n = record.t_s.size();
  if (n == 0) throw std::invalid_argument("reconstruction: the record has no samples");
  if (record.angular_velocity_rad_s.size() != n || record.specific_force_m_s2.size() != n) {
    throw std::invalid_argument("reconstruction: the record's times, rates and forces differ in count");
  }
}
void validate(const StreamedRecordInterpolant& record, const InitialState& initial) {
  if (record.size() == 0) throw std::invalid_argument("reconstruction: the record has no samples");
  if (initial.t_s > record.t_last_s()) throw std::invalid_argument("reconstruction: initial time after the record");
  if (!initial.orientation.allFinite() || !initial.position_m.allFinite() || !initial.velocity_m_s.allFinite()) {
    throw std::invalid_argument("reconstruction: initial state is not finite");
  }
}

}  // namespace

Trajectory reconstruct(const ImuRecord& record, const InitialState& initial, const ReconstructionOptions& options) {
  Trajectory out;
  out.samples.reserve(record.t_s.size() + 1);
  out.stats = reconstruct(record, initial, options, [&](const PoseSample& s) { out.samples.push_back(s); });
  return out;
}

ReconstructionStats reconstruct(ImuRecord record, const InitialState& initial, const ReconstructionOptions& options,
                                const std::function<void(const PoseSample&)>& on_sample) {
  validate(record);
  StreamedRecordInterpolant interpolant(options.interpolation);
  for (std::size_t i = 0; i < record.t_s.size(); ++i) {
    interpolant.append(record.t_s[i], record.angular_velocity_rad_s[i], record.specific_force_m_s2[i]);
  }
  record = {};
  if (!interpolant.finish(options.stop_requested)) {
    throw ReconstructionInterrupted("reconstruction: interrupted while interpolating the record");
  }
  return reconstruct(interpolant, initial, options, on_sample);
}

ReconstructionStats reconstruct(const StreamedRecordInterpolant& record, const InitialState& initial,
                                const ReconstructionOptions& options,
                                const std::function<void(const PoseSample&)>& on_sample) {
  validate(record, initial);
  const Eigen::Vector3d gravity_world(0, 0, -options.gravity_m_s2);

  SUNContext raw_ctx = nullptr;
  check(SUNContext_Create(nullptr, &raw_ctx), "SUNContext_Create");
  ContextPtr ctx(raw_ctx);
  VectorPtr y(check_created(N_VNew_Serial(9, ctx.get()), "N_VNew_Serial"));
  VectorPtr dense(check_created(N_VNew_Serial(9, ctx.get()), "N_VNew_Serial"));
  // CVODE clones y for its own vectors, and the dense output is written through its own operations.
  use_compiled_serial_ops(y.get());
  use_compiled_serial_ops(dense.get());
  from_matrix(initial.orientation, N_VGetArrayPointer(y.get()));
  CvodePtr mem(check_created(CVodeCreate(CV_ADAMS, ctx.get()), "CVodeCreate"));
  check(CVodeInit(mem.get(), &orientation_rhs, initial.t_s, y.get()), "CVodeInit");
  check(CVodeSetUserData(mem.get(), const_cast<StreamedRecordInterpolant*>(&record)), "CVodeSetUserData");
  check(CVodeSStolerances(mem.get(), options.relative_tolerance, options.absolute_tolerance), "CVodeSStolerances");
  SolverPtr fixed_point(check_created(SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get()), "SUNNonlinSol_FixedPoint"));
  check(CVodeSetNonlinearSolver(mem.get(), fixed_point.get()), "CVodeSetNonlinearSolver");
  check(CVodeSetMaxNumSteps(mem.get(), options.max_steps_per_sample), "CVodeSetMaxNumSteps");

  ReconstructionStats stats;
  auto record_sample = [&](double t_s, const Eigen::Matrix3d& r, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
    PoseSample s;
    s.t_s = t_s;
    s.orientation = r;
    s.position_m = p;
    s.velocity_m_s = v;
    s.angles = nautical_from_rotation(r);
    stats.max_orthogonality_error = std::max(
        stats.max_orthogonality_error,
        (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().rowwise().sum().maxCoeff());
    on_sample(s);
  };

  Eigen::Matrix3d r_prev = initial.orientation;
  Eigen::Vector3d v = initial.velocity_m_s, p = initial.position_m;
  double t_prev = initial.t_s;
  record_sample(t_prev, r_prev, p, v);
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  LobattoStats quadrature_stats;
  const std::size_t record_size = record.size();
  for (std::size_t i = record.upper_bound(initial.t_s); i < record_size; ++i) {
    if (options.stop_requested && options.stop_requested()) {
      throw ReconstructionInterrupted("reconstruction: interrupted at t = " + std::to_string(t_prev) + " s");
    }
    const double t_stop = record.t_s(i);
    check(CVodeSetStopTime(mem.get(), t_stop), "CVodeSetStopTime");
    double t_reached = t_prev;
    while (t_reached < t_stop) {
      const int flag = CVode(mem.get(), t_stop, y.get(), &t_reached, CV_ONE_STEP);
      check(flag, "CVode");
      const Eigen::Matrix3d r_now = to_matrix(N_VGetArrayPointer(y.get()));
      // Quadrature over the step just taken; R inside it from CVODE's interpolating polynomial.
      const double lo = t_prev, hi = t_reached;
      auto acceleration = [&](double s) -> Eigen::Vector3d {
        Eigen::Matrix3d r;
        if (s <= lo) {
          r = r_prev;
        } else if (s >= hi) {
          r = r_now;
        } else {
          check(CVodeGetDky(mem.get(), s, 0, dense.get()), "CVodeGetDky");
          r = to_matrix(N_VGetArrayPointer(dense.get()));
        }
        return r * record.specific_force_at(s) + gravity_world;
      };
      auto integrand = [&](double s) -> Vector6 {
        const Eigen::Vector3d a = acceleration(s);
        Vector6 g;
        g << a, (hi - s) * a;
        return g;
      };
      LobattoOptions step_quadrature = options.quadrature;
      // The tolerance is for the whole record: each step gets its share.
      const double span = std::max(record.t_last_s() - initial.t_s, hi - lo);
      step_quadrature.absolute_tolerance = options.quadrature.absolute_tolerance * (hi - lo) / span;
      const Vector6 integral = integrate_lobatto<Vector6>(integrand, lo, hi, step_quadrature, &quadrature_stats);
      p += v * (hi - lo) + integral.tail<3>();
      v += integral.head<3>();
      r_prev = r_now;
      t_prev = t_reached;
    }
    record_sample(t_prev, r_prev, p, v);
  }
  long steps = 0, rhs = 0;
  check(CVodeGetNumSteps(mem.get(), &steps), "CVodeGetNumSteps");
  check(CVodeGetNumRhsEvals(mem.get(), &rhs), "CVodeGetNumRhsEvals");
  stats.solver_steps = steps;
  stats.solver_rhs_evaluations = rhs;
  stats.quadrature_evaluations = quadrature_stats.evaluations;
  return stats;
}

}  // namespace hil::reconstruction
