// TIMClab's model (src/ of github.com/TIMClab-CAMI/Modeling-and-Control-of-Concentric-Tube-
// Continuum-Robots: Gauss-Newton on the unknown initial state, RK4 with nIntPoints nodes per
// segment) on cannula's side-by-side walk, with and without its tip force (Compute<LOAD>). Each
// Compute starts from the previous row's solution, as their model keeps it. cannula's own harness
// code, built against a local checkout by benches/peers/side-by-side.sh, once per nIntPoints.
//
//   timclab_walk DIR REPS: reads DIR/robot.csv, DIR/walk.csv, DIR/force.csv (cannula's order:
//   outer tube first; their tube 1 is the innermost, q = (beta_1..3, alpha_1..3)), writes
//   DIR/timclab-<model>-<nIntPoints>.csv (tips [m]) and prints
//   timclab,<model>,<nIntPoints>,<median us per solve>,<Gauss-Newton passes/row>.
#include <chrono>
#include <cstdio>
#include <vector>
#include "walk_files.h"
#include "CtrModel.h"

using namespace Eigen;
using namespace CTR_CONST;

int main(int argc, char **argv) {
  if (argc < 3) { std::fprintf(stderr, "usage: timclab_walk DIR REPS\n"); return 2; }
  std::string dir = argv[1];
  int reps = std::atoi(argv[2]);
  auto robot = read_csv(dir + "/robot.csv"), walk = read_csv(dir + "/walk.csv"), force = read_csv(dir + "/force.csv");
  if (robot.size() != 3 || n != 3) { std::fprintf(stderr, "three tubes expected\n"); return 2; }
  parameters p{};
  for (int i = 0; i < 3; ++i) {  // their tube i = cannula's tube 2 - i
    const auto &t = robot[2 - i];
    p.E(i) = t[5];
    p.mu(i) = t[5] / (2.0 * t[6]) - 1.0;  // G = E / (2 (1 + mu))
    p.Ux(i) = t[4];
    p.l(i) = t[2];
    p.l_k(i) = t[2] - t[3];
    p.rIn(i) = 0.5 * t[1];
    p.rOut(i) = 0.5 * t[0];
  }
  p.offset.setZero();
  std::vector<Vector<double, NB_Q>> qs;
  for (const auto &r : walk) {
    Vector<double, NB_Q> q;
    q << r[5], r[4], r[3], r[2], r[1], r[0];
    qs.push_back(q);
  }
  for (int loads = 0; loads < 2; ++loads) {
    p.force = loads ? Vector3d(force[0][0], force[0][1], force[0][2]) : Vector3d::Zero();
    std::vector<double> per;
    std::vector<Vector3d> tips;
    double passes = 0;
    for (int rep = 0; rep < reps; ++rep) {
      CtrModel ctr(p);
      ctr.Compute<LOAD>(qs[0]);  // the walk's first row, not timed (as cannula's first row)
      tips.assign(1, ctr.GetX());
      long total = 0;
      auto t0 = std::chrono::steady_clock::now();
      for (size_t k = 1; k < qs.size(); ++k) {
        int it = ctr.Compute<LOAD>(qs[k]);
        if (it < 0) { std::fprintf(stderr, "row %zu did not converge\n", k); return 1; }
        total += it;
        tips.push_back(ctr.GetX());
      }
      auto t1 = std::chrono::steady_clock::now();
      per.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / (qs.size() - 1));
      passes = double(total) / (qs.size() - 1);
    }
    report(dir, "timclab", loads, nIntPoints, per, passes, tips);
  }
  return 0;
}
