#include "hil/reconstruction/calibration_fit.hpp"

#include <random>

#include <gtest/gtest.h>

namespace hil::reconstruction {
namespace {

// A unit whose measurement is M·x + b: the fit must return C = M⁻¹ and the offset −M⁻¹·b.
struct Unit {
  Eigen::Matrix3d m;
  Eigen::Vector3d b;
  Unit() {
    m << 1.01, 0.003, -0.002, 0.001, 0.995, 0.004, -0.003, 0.002, 1.002;
    b << 0.05, -0.02, 0.1;
  }
};

TEST(CalibrationFit, SixStaticFacesRecoverMatrixAndOffset) {
  const Unit unit;
  const double g = 9.80665;
  Eigen::Matrix3Xd imposed(3, 6), measured(3, 6);
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = 0; sign < 2; ++sign) {
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      f(axis) = sign ? -g : g;
      imposed.col(2 * axis + sign) = f;
      measured.col(2 * axis + sign) = unit.m * f + unit.b;
    }
  }
  const CalibrationFit fit = fit_triad_calibration(imposed, measured, true, "accelerometers");
  EXPECT_LT((fit.calibration.matrix - unit.m.inverse()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((fit.calibration.offset + unit.m.inverse() * unit.b).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(fit.residual_max.maxCoeff(), 1e-12);
  for (int i = 0; i < 6; ++i) EXPECT_LT((fit.calibration.apply(measured.col(i)) - imposed.col(i)).norm(), 1e-12);
}

TEST(CalibrationFit, NoiseAveragesOut) {
  const Unit unit;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.01);
  std::uniform_real_distribution<double> rate(-1, 1);
  const int n = 2000;
  Eigen::Matrix3Xd imposed(3, n), measured(3, n);
  for (int i = 0; i < n; ++i) {
    imposed.col(i) = Eigen::Vector3d(rate(rng), rate(rng), rate(rng));
    measured.col(i) = unit.m * imposed.col(i) + unit.b + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  const CalibrationFit fit = fit_triad_calibration(imposed, measured, true, "gyros");
  EXPECT_LT((fit.calibration.matrix - unit.m.inverse()).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_NEAR(fit.residual_rms.mean(), 0.01, 1e-3);
}

TEST(CalibrationFit, RejectsMotionsThatDoNotSpanTheAxes) {
  Eigen::Matrix3Xd only_x(3, 5);
  only_x.setZero();
  only_x.row(0) << 1, 2, 3, 4, 5;
  EXPECT_THROW(fit_triad_calibration(only_x, only_x, false, "gyros"), std::invalid_argument);
  EXPECT_THROW(fit_triad_calibration(Eigen::Matrix3Xd(3, 2), Eigen::Matrix3Xd(3, 2), true, "gyros"),
               std::invalid_argument);
  EXPECT_THROW(fit_triad_calibration(Eigen::Matrix3Xd::Zero(3, 6), Eigen::Matrix3Xd::Zero(3, 5), true, "gyros"),
               std::invalid_argument);
}

}  // namespace
}  // namespace hil::reconstruction
