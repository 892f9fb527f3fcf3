#include "components/nn/init.hpp"

#include <Eigen/QR>
#include <cmath>

namespace erts::nn {

template <class T>
void orthogonal_init(Eigen::Ref<Matrix<T>> w, double gain, rng::Generator& rng) {
  const Index rows = w.rows(), cols = w.cols();
  if (rows == 0 || cols == 0) return;
  // Draw the (rows x cols) Gaussian in row-major order, then work on its tall orientation.
  Matrix<double> a(rows, cols);
  for (Index r = 0; r < rows; ++r)
    for (Index c = 0; c < cols; ++c) a(r, c) = rng.standard_normal();
  const bool wide = rows < cols;
  if (wide) a.transposeInPlace();
  const Index n = a.rows(), k = a.cols();  // n >= k
  Eigen::HouseholderQR<Matrix<double>> qr(a);
  Matrix<double> q = qr.householderQ() * Matrix<double>::Identity(n, k);
  const Matrix<double>& r = qr.matrixQR();
  for (Index j = 0; j < k; ++j)
    if (r(j, j) < 0.0) q.col(j) = -q.col(j);
  q *= gain;
  if (wide)
    w = q.transpose().cast<T>();
  else
    w = q.cast<T>();
}

template <class T>
void xavier_uniform_init(Eigen::Ref<Matrix<T>> w, double gain, rng::Generator& rng) {
  const double a =
      gain * std::sqrt(6.0 / static_cast<double>(w.rows() + w.cols() > 0 ? w.rows() + w.cols() : 1));
  for (Index r = 0; r < w.rows(); ++r)
    for (Index c = 0; c < w.cols(); ++c) w(r, c) = static_cast<T>(rng.uniform(-a, a));
}

template void orthogonal_init<float>(Eigen::Ref<Matrix<float>>, double, rng::Generator&);
template void orthogonal_init<double>(Eigen::Ref<Matrix<double>>, double, rng::Generator&);
template void xavier_uniform_init<float>(Eigen::Ref<Matrix<float>>, double, rng::Generator&);
template void xavier_uniform_init<double>(Eigen::Ref<Matrix<double>>, double, rng::Generator&);

}  // namespace erts::nn
