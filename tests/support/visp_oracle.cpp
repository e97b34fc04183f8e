// See visp_oracle.hpp. Built as C++17.
#include "visp_oracle.hpp"

#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include <vector>

namespace fulcrum::test::visp {

void pointInteraction(double x, double y, double Z, double L[12]) {
  vpFeaturePoint p;
  p.buildFrom(x, y, Z);
  const vpMatrix m = p.interaction();
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 6; ++c) L[6 * r + c] = m[r][c];
  }
}

void controlLaw(int n, const double* x, const double* y, const double* Z, const double* xd, const double* yd,
                double lambda, double v[6]) {
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
  task.setLambda(lambda);
  std::vector<vpFeaturePoint> p(static_cast<std::size_t>(n)), pd(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    p[static_cast<std::size_t>(i)].buildFrom(x[i], y[i], Z[i]);
    pd[static_cast<std::size_t>(i)].buildFrom(xd[i], yd[i], Z[i]);
    task.addFeature(p[static_cast<std::size_t>(i)], pd[static_cast<std::size_t>(i)]);
  }
  const vpColVector out = task.computeControlLaw();
  for (int k = 0; k < 6; ++k) v[k] = out[k];
}

}  // namespace fulcrum::test::visp
