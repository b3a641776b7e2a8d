#include "scour/coupling/grain_forces.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace scour::coupling {

double dallavalle_cd(double re) {
  const double a = 0.63 + 4.8 / std::sqrt(re);
  return a * a;
}

double di_felice_chi(double re) {
  const double t = 1.5 - std::log10(re);
  return 3.7 - 0.65 * std::exp(-0.5 * t * t);
}

template <int D>
Eigen::Matrix<double, D, 1> di_felice_drag(const Eigen::Matrix<double, D, 1>& slip, double d, double rho,
                                           double nu, double eps) {
  const double u = slip.norm();
  if (u == 0.0 || d <= 0.0) return Eigen::Matrix<double, D, 1>::Zero();
  const double re = eps * u * d / nu;
  const double area = 0.25 * std::numbers::pi * d * d;
  const double k = 0.5 * rho * dallavalle_cd(re) * area * eps * eps * u * std::pow(eps, -di_felice_chi(re));
  return k * slip;
}

double wiberg_smith_lift(double u_top, double u_bottom, double d, double rho, double c_lift) {
  const double area = 0.25 * std::numbers::pi * d * d;
  return 0.5 * rho * c_lift * area * (u_top * u_top - u_bottom * u_bottom);
}

double voidage_from_grain_pnd(double grain_pnd, double n0, double eps_min) {
  const double eps = 1.0 - (std::numbers::pi / 6.0) * grain_pnd / n0;
  return std::clamp(eps, eps_min, 1.0);
}

template Eigen::Matrix<double, 2, 1> di_felice_drag<2>(const Eigen::Matrix<double, 2, 1>&, double, double, double,
                                                       double);
template Eigen::Matrix<double, 3, 1> di_felice_drag<3>(const Eigen::Matrix<double, 3, 1>&, double, double, double,
                                                       double);

}  // namespace scour::coupling
