// The Vanderbilt reference kinematics (ReferenceCannulaKinematics of
// github.com/medlabprojects/ConcentricTubeMexLibrary: RK8 between its integration points) on
// cannula's side-by-side walk, with and without its external-loads option. cannula's own harness
// code, built against a local checkout by benches/peers/side-by-side.sh.
//
// Their code integrates one initial-value problem from the distal tip angles psiL; the boundary-
// value problem (psi at the tubes' bases = alpha) is solved here by Newton's method on psiL with
// their own Jacobian d psi(base) / d psiL (the Zta matrix, ComputeStability), warm-started from the
// row before with the same first-order predictor cannula uses (Zta's beta columns). Their tip load
// is constant in the tip frame; the walk's force is constant in the plate frame, so each Newton
// iteration re-expresses it in the tip frame of the iteration before (a fixed point that
// converges with Newton, counted in the time).
//
//   vanderbilt_walk DIR REPS: reads DIR/robot.csv, DIR/walk.csv, DIR/force.csv (cannula's order:
//   outer tube first; their tube 0 is the innermost), writes DIR/vanderbilt-<model>-<points>.csv
//   (tips [m]) and prints vanderbilt,<model>,<points>,<median us per solve>,<Newton passes/row>.
//   <points> is their n_normal_points (integration points added over the normal intervals).
#include <chrono>
#include <cstdio>
#include <vector>
#include "walk_files.h"
#include "BasicFunctions.h"
#include "Tube.h"
#include "Kinematics.h"

using namespace CTR;
using namespace CTR::Functions;
typedef constant_fun<Eigen::Vector2d> CurvFun;
typedef std::tuple<Tube<CurvFun>, Tube<CurvFun>, Tube<CurvFun>> Cannula3;
typedef DeclareOptions<Option::ComputeGeometry, Option::ComputeStability>::options Free;
typedef DeclareOptions<Option::ComputeGeometry, Option::ComputeStability, Option::ExternalLoads>::options Loaded;

struct Config {
  Eigen::Vector3d PsiL, Beta, Ftip, Ttip;
};

static Eigen::Matrix3d rotation(const Eigen::Vector4d &q) {  // (w, x, y, z)
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
}

struct Walk {
  std::vector<Eigen::Vector3d> alpha, beta;  // their order: innermost first
};

template <typename O>
static std::vector<Eigen::Vector3d> run(const Cannula3 &C, const Walk &w, const Eigen::Vector3d &force, bool loads,
                                        int points, double &passes) {
  const double tol = 1e-12;  // rad on psi(base) - alpha, as cannula's Newton
  std::vector<Eigen::Vector3d> tips;
  Config q;
  q.PsiL = w.alpha[0];
  q.Ftip.setZero();
  q.Ttip.setZero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 6> Z;  // d psi(base) / d (psiL, beta) at the last row
  bool have_z = false;
  long total = 0;
  for (size_t k = 0; k < w.alpha.size(); ++k) {
    q.Beta = w.beta[k];
    if (have_z) {  // first-order predictor from the row before
      Eigen::Vector3d d = (w.alpha[k] - w.alpha[k - 1]) - Z.rightCols<3>() * (w.beta[k] - w.beta[k - 1]);
      q.PsiL += Z.leftCols<3>().partialPivLu().solve(d);
    }
    Eigen::Vector3d tip;
    for (int it = 0; it < 50; ++it) {
      if (loads) q.Ftip = R.transpose() * force;
      auto ret = Kinematics(C, q, O(), points);
      ++total;
      Eigen::Vector3d r = ret.y_final.Psi - w.alpha[k];
      Eigen::Matrix3d Rn = rotation(ret.qTip);
      double moved = loads ? (Rn.transpose() * force - q.Ftip).norm() : 0.0;
      R = Rn;
      tip = ret.pTip;
      Z = ret.y_final.Zta.template topRows<3>();
      if (r.lpNorm<Eigen::Infinity>() < tol && moved < 1e-12) break;
      q.PsiL -= Z.leftCols<3>().partialPivLu().solve(r);
    }
    have_z = true;
    tips.push_back(tip);
  }
  passes = double(total) / w.alpha.size();
  return tips;
}

int main(int argc, char **argv) {
  if (argc < 3) { std::fprintf(stderr, "usage: vanderbilt_walk DIR REPS\n"); return 2; }
  std::string dir = argv[1];
  int reps = std::atoi(argv[2]);
  auto robot = read_csv(dir + "/robot.csv"), walk = read_csv(dir + "/walk.csv"), force = read_csv(dir + "/force.csv");
  if (robot.size() != 3) { std::fprintf(stderr, "three tubes expected\n"); return 2; }
  // Their tube 0 is the innermost: cannula's last. make_annular_tube(L, Lt, OD, ID, k, E, G),
  // precurvature along the tube frame's x axis (cannula's convention).
  auto tube = [&](int i) {
    const auto &t = robot[2 - i];
    return make_annular_tube(t[2], t[3], t[0], t[1], CurvFun(t[4] * Eigen::Vector2d::UnitX()), t[5], t[6]);
  };
  Cannula3 C = std::make_tuple(tube(0), tube(1), tube(2));
  Walk w;
  for (const auto &r : walk) {
    w.alpha.emplace_back(r[2], r[1], r[0]);
    w.beta.emplace_back(r[5], r[4], r[3]);
  }
  Eigen::Vector3d f(force[0][0], force[0][1], force[0][2]);
  for (int loads = 0; loads < 2; ++loads) {
    // The finest setting is this code's own converged reference (timed once).
    for (int points : {0, 4, 8, 16, 32, 64, 256}) {
      std::vector<double> per;
      std::vector<Eigen::Vector3d> tips;
      double passes = 0;
      for (int rep = 0; rep < (points >= 64 ? 1 : reps); ++rep) {
        auto t0 = std::chrono::steady_clock::now();
        tips = loads ? run<Loaded>(C, w, f, true, points, passes) : run<Free>(C, w, f, false, points, passes);
        auto t1 = std::chrono::steady_clock::now();
        per.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / w.alpha.size());
      }
      report(dir, "vanderbilt", loads, points, per, passes, tips);
    }
  }
  return 0;
}
