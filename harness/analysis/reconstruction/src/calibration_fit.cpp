#include "hil/reconstruction/calibration_fit.hpp"

#include <stdexcept>

namespace hil::reconstruction {

CalibrationFit fit_triad_calibration(const Eigen::Matrix3Xd& imposed, const Eigen::Matrix3Xd& measured,
                                     bool with_offset, const std::string& what) {
  const Eigen::Index n = measured.cols();
  const Eigen::Index rows = with_offset ? 4 : 3;
  if (imposed.cols() != n) throw std::invalid_argument(what + ": imposed and measured differ in count");
  if (n < rows) {
    throw std::invalid_argument(what + ": " + std::to_string(n) + " measurements cannot determine " +
                                std::to_string(3 * rows) + " coefficients");
  }
  if (!imposed.allFinite() || !measured.allFinite()) throw std::invalid_argument(what + ": non-finite measurement");
  Eigen::MatrixXd s(rows, n);
  s.topRows(3) = measured;
  if (with_offset) s.row(3).setOnes();
  // C = L·Sᵀ·(S·Sᵀ)⁻¹, solved as the least-squares problem Sᵀ·Cᵀ = Lᵀ by column-pivoted QR rather than
  // by forming the inverse: the same minimiser, without squaring the condition number.
  const Eigen::MatrixXd sst = s * s.transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(sst);
  const double sigma_max = svd.singularValues()(0), sigma_min = svd.singularValues()(rows - 1);
  if (!(sigma_min > sigma_max * 1e-13)) {
    throw std::invalid_argument(what + ": the measurements do not span the axes (S·Sᵀ is singular)");
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(s.transpose());
  const Eigen::MatrixXd c = qr.solve(imposed.transpose()).transpose();  // 3 × rows
  CalibrationFit fit;
  fit.calibration.matrix = c.leftCols(3);
  if (with_offset) fit.calibration.offset = c.col(3);
  fit.condition_number = sigma_max / sigma_min;
  const Eigen::Matrix3Xd residual = (c * s) - imposed;
  fit.residual_rms = (residual.array().square().rowwise().sum() / static_cast<double>(n)).sqrt();
  fit.residual_max = residual.cwiseAbs().rowwise().maxCoeff();
  return fit;
}

}  // namespace hil::reconstruction
