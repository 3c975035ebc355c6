// TIMClab's line-tracking demo (demo/002_control_line.cpp of
// github.com/TIMClab-CAMI/Modeling-and-Control-of-Concentric-Tube-Continuum-Robots) re-run
// without its plot and its sleeps: the same robot (parameters.csv), the same start q, target
// (+20 mm in x and y), gain, weights and 40 Hz step, the same generalised damped least squares.
// Built against a local checkout by benches/peers/timclab-line.sh; cannula's own harness code.
// Prints one CSV row per control step: k, q (beta1..3 [m], alpha1..3 [rad]), X [m], the Gauss-
// Newton iterations of that Compute and its wall time [us]; then the repeated timing.
#include <chrono>
#include <cstdio>
#include <vector>
#include <algorithm>
#include "CtrModel.h"
#include "pinv.h"

using namespace Eigen;
using namespace CTR_CONST;

struct Run { std::vector<Vector<double, NB_Q>> q; std::vector<Vector3d> x; std::vector<int> it; std::vector<double> us; };

static Run run(const parameters &p) {
  CtrModel ctr(p);
  Vector<double, NB_Q> q;
  q << -0.3, -0.2, -0.1, 0.0, 0.0, 0.0;
  ctr.Compute<LOAD_J>(q);
  Vector3d X = ctr.GetX();
  const Vector3d Xd = X + Vector3d(20e-3, 20e-3, 0.0);
  constexpr double dt = 0.025, epsilon = 0.1e-3;
  const double lambda = p.lambda;
  Matrix<double, 6, 6> W0 = Vector<double, 6>(p.w(0), p.w(0), p.w(0), p.w(1), p.w(1), p.w(1)).asDiagonal();
  Matrix<double, 6, 6> W1 = Vector<double, 6>(p.w(2), p.w(2), p.w(2), p.w(3), p.w(3), p.w(3)).asDiagonal();
  Run r;
  r.q.push_back(q); r.x.push_back(X); r.it.push_back(0); r.us.push_back(0.0);
  for (int k = 0; (Xd - X).norm() > epsilon && k < 1000; ++k) {
    Vector<double, 6> v0;
    v0 << lambda * (Xd - X) / dt, Vector3d::Zero();
    Matrix<double, 6, 6> J = ctr.GetJ();
    Matrix<double, 6, 6> temp = J.transpose() * W0 * J + W1;
    Vector<double, 6> qp = pinv(temp) * (J.transpose() * W0 * v0);
    q += qp * dt;
    auto t0 = std::chrono::steady_clock::now();
    int it = ctr.Compute<LOAD_J>(q);
    auto t1 = std::chrono::steady_clock::now();
    X = ctr.GetX();
    r.q.push_back(q); r.x.push_back(X); r.it.push_back(it);
    r.us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  return r;
}

int main(int argc, char **argv) {
  std::vector<parameters> ps;
  if (argc < 2 || loadParameters(argv[1], ps) != 0) { std::fprintf(stderr, "usage: timclab_line parameters.csv\n"); return 2; }
  Run r = run(ps[0]);
  std::printf("k,beta1_m,beta2_m,beta3_m,alpha1_rad,alpha2_rad,alpha3_rad,x_m,y_m,z_m,iterations,us\n");
  for (size_t k = 0; k < r.q.size(); ++k) {
    const auto &q = r.q[k]; const auto &x = r.x[k];
    std::printf("%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.3f\n", k, q(0), q(1), q(2), q(3), q(4), q(5), x(0), x(1), x(2), r.it[k], r.us[k]);
  }
  // Repeated timing: the whole control loop 20 times, median time per control step.
  std::vector<double> per;
  for (int rep = 0; rep < 20; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    Run again = run(ps[0]);
    auto t1 = std::chrono::steady_clock::now();
    per.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / again.q.size());
  }
  std::sort(per.begin(), per.end());
  std::printf("# median_us_per_step,%.3f\n", per[per.size() / 2]);
  return 0;
}
