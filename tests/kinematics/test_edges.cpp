// The kinematics at their edges: joints exactly at, one ulp inside and one ulp outside their limits
// (J6 at ±2π too), a stretched elbow with a straight wrist, and NaN / Inf in every field of every
// parameter struct a loop-rate function takes.
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/kinematics/instrument.hpp"
#include "fulcrum/kinematics/joint_limits.hpp"
#include "fulcrum/kinematics/opw.hpp"
#include "fulcrum/kinematics/robots.hpp"
#include "fulcrum/kinematics/serial_chain.hpp"
#include "fulcrum/kinematics/system_config.hpp"
#include "fulcrum/kinematics/trocar.hpp"
#include "kinematics_test_util.hpp"

namespace fulcrum::kinematics {
namespace {

using core::Isometry3d;

// a − b reduced to (−π, π].
double angleDistance(double a, double b) { return std::abs(std::remainder(a - b, 2 * std::numbers::pi)); }

double weightedCost(const JointVector<double>& q, const JointVector<double>& seed) { return (q - seed).squaredNorm(); }

// forward → inverse(seed = q) → nearest(seed = q): the configuration found from q's own pose.
Status findAgain(const OpwParams<double>& p, const JointLimits<double, 6>& limits, const JointVector<double>& q,
                 JointVector<double>& out) {
  Isometry3d T;
  OpwSolutions<double> sol;
  Status s = forward(p, q, T);
  if (s == Status::kOk) s = inverse(p, T, q, sol);
  if (s == Status::kOk) s = nearest(sol, limits, q, out);
  return s;
}

// forward → inverse(seed = q) → nearest(seed = q) must find q again (mod 2π) or a configuration no
// farther from the seed, whenever `contains(q)` holds.
struct AtLimitStats {
  std::size_t contained = 0, failed = 0, other = 0;
  double worst_deviation = 0;
};

AtLimitStats checkAtLimits(const OpwParams<double>& p, const JointLimits<double, 6>& limits, std::size_t n,
                           std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  AtLimitStats st;
  for (std::size_t t = 0; t < n; ++t) {
    JointVector<double> q;
    for (int j = 0; j < 6; ++j) q(j) = limits.lower(j) + (limits.upper(j) - limits.lower(j)) * u(rng);
    const int at_limit = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < at_limit; ++k) {
      const int j = static_cast<int>(rng() % 6);
      const double lim = (rng() & 1U) != 0 ? limits.upper(j) : limits.lower(j);
      const int mode = static_cast<int>(rng() % 3);  // at, 1 ulp inside, 1 ulp outside
      q(j) = mode == 0 ? lim : std::nextafter(lim, mode == 1 ? 0.0 : (lim > 0 ? 10.0 : -10.0));
    }
    if (!limits.contains(q)) continue;
    ++st.contained;
    JointVector<double> out;
    if (findAgain(p, limits, q, out) != Status::kOk) {
      ++st.failed;
      continue;
    }
    EXPECT_TRUE(limits.contains(out)) << "nearest returns a configuration inside the limits";
    double dev = 0;
    for (int j = 0; j < 6; ++j) dev = std::max(dev, angleDistance(out(j), q(j)));
    if (dev > 1e-8 && weightedCost(out, q) > 1e-16) ++st.other;
    if (dev <= 1e-8) st.worst_deviation = std::max(st.worst_deviation, dev);
  }
  return st;
}

TEST(KinematicsEdges, JointsAtTheirLimitsAreFoundAgainByNearest) {
  const auto p = makeRv6sl<double>();
  const auto limits = makeRv6slLimits<double>();
  const AtLimitStats st = checkAtLimits(p, limits, fulcrum::test::randomCount(1000000), fulcrum::test::kSeed + 300);
  EXPECT_EQ(st.failed, 0U) << "of " << st.contained;
  EXPECT_EQ(st.other, 0U) << "of " << st.contained;
  EXPECT_LE(st.worst_deviation, 1e-9);
  std::printf("[ limits ] %zu configurations inside the limits with joints at / 1 ulp from them: %zu failed, "
              "%zu elsewhere; worst deviation from the original %.2g rad\n",
              st.contained, st.failed, st.other, st.worst_deviation);
}

TEST(KinematicsEdges, JointsAtLimitsOnEveryParameterSet) {
  for (const auto& r : test::allRobots()) {
    const AtLimitStats st = checkAtLimits(r.params, r.limits, fulcrum::test::randomCount(20000), fulcrum::test::kSeed + 301);
    EXPECT_EQ(st.failed, 0U) << r.name;
    EXPECT_EQ(st.other, 0U) << r.name;
  }
}

TEST(KinematicsEdges, TheReportedConfigurationsAtLimits) {
  // Found by an independent KDL-based oracle: J3, J4, J5 at their limits (kNoSolutionInLimits), and
  // J3 at its limit coming back 4.4e-16 over it (nearest jumped to a branch 4.9 rad away).
  const auto p = makeRv6sl<double>();
  const auto limits = makeRv6slLimits<double>();
  const JointVector<double> cases[2] = {
      (JointVector<double>() << 0.071188511289803677, 1.1371945099147962, 2.8972465583105871, 2.7925268031909272,
       2.0943951023931953, 2.6077229813801868)
          .finished(),
      (JointVector<double>() << -1.1962778099000275, -0.54071585360139829, 2.8972465583105871, 0.018180970930995244,
       0.30258823485570163, -1.9802138727777168)
          .finished()};
  for (const auto& q : cases) {
    ASSERT_TRUE(limits.contains(q));
    JointVector<double> out;
    ASSERT_EQ(findAgain(p, limits, q, out), Status::kOk);
    EXPECT_LE((out - q).cwiseAbs().maxCoeff(), 1e-9) << out.transpose();
  }
}

TEST(KinematicsEdges, J6AtPlusMinusTwoPi) {
  const auto p = makeRv6sl<double>();
  const auto limits = makeRv6slLimits<double>();
  ASSERT_DOUBLE_EQ(limits.upper(5), 2 * std::numbers::pi);
  std::mt19937_64 rng(fulcrum::test::kSeed + 302);
  for (int t = 0; t < 2000; ++t) {
    JointVector<double> q = test::randomInLimits<double, 6>(limits, rng);
    q(5) = (t % 2 == 0) ? limits.upper(5) : limits.lower(5);
    JointVector<double> out;
    ASSERT_EQ(findAgain(p, limits, q, out), Status::kOk);
    EXPECT_LE((out - q).cwiseAbs().maxCoeff(), 1e-9) << "the 2π copy at the limit itself";
  }
}

TEST(KinematicsEdges, NearestCopySnapsOnlyWithinTheTolerance) {
  constexpr double kTol = JointLimits<double, 1>::kSnapTolerance;
  double out = 0;
  ASSERT_TRUE(nearestCopyInLimits(1.0 + 0.5 * kTol, 1.0, -1.0, 1.0, out));
  EXPECT_EQ(out, 1.0) << "snapped onto the limit";
  EXPECT_FALSE(nearestCopyInLimits(1.0 + 2 * kTol, 1.0, -1.0, 1.0, out));
  ASSERT_TRUE(nearestCopyInLimits(std::nextafter(0.0, -1.0), 2 * std::numbers::pi, -2 * std::numbers::pi, 2 * std::numbers::pi, out));
  EXPECT_EQ(out, 2 * std::numbers::pi) << "−ulp + 2π lands on the 2π limit";
}

TEST(KinematicsEdges, StretchedElbowWithStraightWristKeepsJ4OfTheSeed) {
  // At a stretched elbow the wrist centre fixes the elbow angle only to ~1.5e-8 rad; with q5 = 0 that
  // rounding read as a wrist tilt and J4 came out 0 or π instead of the seed's (1/3 of the cases).
  const auto p = makeRv6sl<double>();
  const double psi3 = std::atan2(p.a2, p.c3);  // θ3 = −ψ3 stretches the elbow
  std::mt19937_64 rng(fulcrum::test::kSeed + 303);
  std::uniform_real_distribution<double> u(-1, 1);
  int followed = 0;
  const int n = 20000;
  double worst_pose = 0;
  for (int t = 0; t < n; ++t) {
    JointVector<double> q;
    q << 1.5 * u(rng), 1.2 * u(rng), -psi3 + (t % 2 == 0 ? 0.0 : 1e-9 * u(rng)), 2.5 * u(rng), 0.0, 3 * u(rng);
    Isometry3d T;
    OpwSolutions<double> sol;
    ASSERT_EQ(forward(p, q, T), Status::kOk);
    ASSERT_EQ(inverse(p, T, q, sol), Status::kOk);
    int best = -1;
    double best_d = 1e9;
    for (int i = 0; i < 8; ++i) {
      if (!sol.valid[i]) continue;
      Isometry3d Ti;
      ASSERT_EQ(forward(p, sol.q[i], Ti), Status::kOk);
      worst_pose = std::max(worst_pose, (Ti.matrix() - T.matrix()).cwiseAbs().maxCoeff());
      const double d = std::max({angleDistance(sol.q[i](0), q(0)), angleDistance(sol.q[i](1), q(1)),
                                 angleDistance(sol.q[i](2), q(2)), std::abs(sol.q[i](4))});
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    ASSERT_GE(best, 0);
    followed += angleDistance(sol.q[best](3), q(3)) < 1e-6 ? 1 : 0;
  }
  EXPECT_EQ(followed, n);
  EXPECT_LE(worst_pose, 1e-14) << "the pose stays exact";
  std::printf("[ stretched elbow, q5 = 0 ] J4 follows the seed in %d of %d; worst pose error %.2g\n", followed, n,
              worst_pose);
}

// The score `widestMargin` maximises, recomputed here from its definition.
double marginScore(const JointVector<double>& q, const JointLimits<double, 6>& l, const OpwSingularity<double>& s) {
  double m = 0.5 * std::min(s.wrist, s.elbow);
  for (int j = 0; j < 6; ++j) {
    m = std::min(m, std::min(q(j) - l.lower(j), l.upper(j) - q(j)) / (l.upper(j) - l.lower(j)));
  }
  return m;
}

TEST(KinematicsEdges, WidestMarginStartsAwayFromLimitsAndSingularities) {
  // The start of `fulcrum-demo --part c --seed 4`: nearest to the gantry's home seed put J4 at
  // −2.735 rad of its −2.793 limit; the first servo motion then crossed it and the arm could only
  // switch branch (refused as an over-speed target). The wrist-flipped branch has J4 = 0.41.
  const auto p = makeRv6sl<double>();
  const auto limits = makeRv6slLimits<double>();
  const JointVector<double> q_near_limit =
      (JointVector<double>() << 0.342, -0.326, 1.834, -2.735, 1.380, 0.279).finished();
  const JointVector<double> home = gantrySeed().robot;
  Isometry3d T;
  OpwSolutions<double> sol;
  ASSERT_EQ(forward(p, q_near_limit, T), Status::kOk);
  ASSERT_EQ(inverse(p, T, home, sol), Status::kOk);
  JointVector<double> qn, qw;
  int bn = -1, bw = -1;
  ASSERT_EQ(nearest(sol, limits, home, qn, &bn), Status::kOk);
  ASSERT_EQ(widestMargin(sol, limits, home, qw, &bw), Status::kOk);
  EXPECT_NEAR(qn(3), -2.735, 1e-9) << "nearest keeps the branch next to J4's limit";
  EXPECT_GT(std::abs(qw(3) - limits.lower(3)), 1.0) << qw.transpose();
  EXPECT_GT(marginScore(qw, limits, sol.singularity[bw]), marginScore(qn, limits, sol.singularity[bn]));
  Isometry3d Tw;
  ASSERT_EQ(forward(p, qw, Tw), Status::kOk);
  EXPECT_LE((Tw.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-14);

  // On random poses: the chosen branch reaches the pose, lies inside the limits and scores at least
  // as well as every other in-limit branch.
  std::mt19937_64 rng(fulcrum::test::kSeed + 304);
  for (int t = 0; t < 5000; ++t) {
    const JointVector<double> q = test::randomInLimits<double, 6>(limits, rng);
    ASSERT_EQ(forward(p, q, T), Status::kOk);
    ASSERT_EQ(inverse(p, T, home, sol), Status::kOk);
    ASSERT_EQ(widestMargin(sol, limits, home, qw, &bw), Status::kOk);
    ASSERT_TRUE(limits.contains(qw));
    ASSERT_EQ(forward(p, qw, Tw), Status::kOk);
    EXPECT_LE((Tw.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    const double chosen = marginScore(qw, limits, sol.singularity[bw]);
    for (int i = 0; i < 8; ++i) {
      OpwSolutions<double> one = sol;
      for (int k = 0; k < 8; ++k) one.valid[k] = k == i && sol.valid[i];
      JointVector<double> qi;
      if (nearest(one, limits, home, qi) != Status::kOk) continue;
      EXPECT_GE(chosen, marginScore(qi, limits, sol.singularity[i]) - 1e-12) << "branch " << i;
    }
  }
  JointVector<double> untouched = JointVector<double>::Constant(7.0);
  EXPECT_EQ(widestMargin(sol, limits, JointVector<double>::Constant(std::nan("")).eval(), untouched),
            Status::kNonFiniteInput);
  JointLimits<double, 6> bad = limits;
  bad.upper(1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(widestMargin(sol, bad, home, untouched), Status::kNonFiniteInput);
  EXPECT_TRUE((untouched.array() == 7.0).all());
}

// --- NaN / Inf in every field of every parameter struct --------------------------------------------

const double kBad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()};

// Runs `call` with each field of `base` (reached through `fields`) set to each bad value and checks
// that the status is not kOk and `untouched()` holds.
template <class Params>
void expectEveryFieldRefused(const Params& base, const std::vector<std::pair<std::string, std::function<double&(Params&)>>>& fields,
                             const std::function<Status(const Params&)>& call, const std::function<bool()>& untouched,
                             const std::string& what) {
  for (const auto& [name, field] : fields) {
    for (const double bad : kBad) {
      Params p = base;
      field(p) = bad;
      const Status s = call(p);
      EXPECT_NE(s, Status::kOk) << what << ": " << name << " = " << bad;
      EXPECT_EQ(s, Status::kNonFiniteInput) << what << ": " << name << " = " << bad;
      EXPECT_TRUE(untouched()) << what << ": " << name << " = " << bad << " wrote its output";
    }
  }
}

template <class Params>
using Fields = std::vector<std::pair<std::string, std::function<double&(Params&)>>>;

Fields<OpwParams<double>> opwFields() {
  using P = OpwParams<double>;
  Fields<P> f = {{"a1", [](P& p) -> double& { return p.a1; }}, {"a2", [](P& p) -> double& { return p.a2; }},
                 {"b", [](P& p) -> double& { return p.b; }},   {"c1", [](P& p) -> double& { return p.c1; }},
                 {"c2", [](P& p) -> double& { return p.c2; }}, {"c3", [](P& p) -> double& { return p.c3; }},
                 {"c4", [](P& p) -> double& { return p.c4; }}};
  for (int i = 0; i < 6; ++i) {
    f.emplace_back("offsets[" + std::to_string(i) + "]", [i](P& p) -> double& { return p.offsets[i]; });
    f.emplace_back("signs[" + std::to_string(i) + "]", [i](P& p) -> double& { return p.signs[i]; });
  }
  return f;
}

template <int N>
Fields<JointLimits<double, N>> limitFields() {
  using L = JointLimits<double, N>;
  Fields<L> f;
  for (int i = 0; i < N; ++i) {
    f.emplace_back("lower(" + std::to_string(i) + ")", [i](L& l) -> double& { return l.lower(i); });
    f.emplace_back("upper(" + std::to_string(i) + ")", [i](L& l) -> double& { return l.upper(i); });
  }
  return f;
}

Fields<InstrumentParams<double>> instrumentFields() {
  using P = InstrumentParams<double>;
  Fields<P> f = {{"shaft_length", [](P& p) -> double& { return p.shaft_length; }},
                 {"pitch_to_yaw", [](P& p) -> double& { return p.pitch_to_yaw; }},
                 {"yaw_to_tip", [](P& p) -> double& { return p.yaw_to_tip; }}};
  for (auto& [name, get] : limitFields<4>()) {
    f.emplace_back("limits." + name, [get = get](P& p) -> double& { return get(p.limits); });
  }
  return f;
}

Fields<Trocar<double>> trocarFields() {
  using T = Trocar<double>;
  return {{"p_world_fulcrum.x", [](T& t) -> double& { return t.p_world_fulcrum.x(); }},
          {"p_world_fulcrum.y", [](T& t) -> double& { return t.p_world_fulcrum.y(); }},
          {"p_world_fulcrum.z", [](T& t) -> double& { return t.p_world_fulcrum.z(); }},
          {"min_depth", [](T& t) -> double& { return t.min_depth; }},
          {"min_outside", [](T& t) -> double& { return t.min_outside; }}};
}

TEST(KinematicsEdges, NonFiniteOpwParametersAreRefusedByEveryFunction) {
  const auto p0 = makeRv6sl<double>();
  const JointVector<double> q = (JointVector<double>() << 0.1, 0.5, 1.0, 0.2, 0.7, -0.3).finished();
  Isometry3d T_target;
  ASSERT_EQ(forward(p0, q, T_target), Status::kOk);
  Isometry3d T;
  T.matrix().setConstant(7.0);
  std::array<core::Vector3<double>, 5> pts;
  for (auto& v : pts) v.setConstant(7.0);
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Constant(7.0);
  OpwSolutions<double> sol;
  for (auto& b : sol.q) b.setConstant(7.0);
  auto solUntouched = [&] {
    for (const auto& b : sol.q) {
      if (!(b.array() == 7.0).all()) return false;
    }
    return true;
  };
  const auto fields = opwFields();
  expectEveryFieldRefused<OpwParams<double>>(
      p0, fields, [&](const OpwParams<double>& p) { return forward(p, q, T); },
      [&] { return (T.matrix().array() == 7.0).all(); }, "forward");
  expectEveryFieldRefused<OpwParams<double>>(
      p0, fields, [&](const OpwParams<double>& p) { return skeleton(p, q, pts); },
      [&] { return (pts[3].array() == 7.0).all(); }, "skeleton");
  expectEveryFieldRefused<OpwParams<double>>(
      p0, fields, [&](const OpwParams<double>& p) { return jacobian(p, q, J); },
      [&] { return (J.array() == 7.0).all(); }, "jacobian");
  expectEveryFieldRefused<OpwParams<double>>(
      p0, fields, [&](const OpwParams<double>& p) { return inverse(p, T_target, q, sol); }, solUntouched,
      "inverse");
  // Finite but invalid parameters: kInvalidArgument.
  OpwParams<double> bad = p0;
  bad.signs[2] = 0.5;
  EXPECT_EQ(inverse(bad, T_target, q, sol), Status::kInvalidArgument);
  bad = p0;
  bad.c2 = 0;
  EXPECT_EQ(forward(bad, q, T), Status::kInvalidArgument);
  bad = p0;
  bad.offsets[0] = 7.0;
  EXPECT_EQ(jacobian(bad, q, J), Status::kInvalidArgument);
  EXPECT_TRUE(solUntouched());
}

TEST(KinematicsEdges, NonFiniteLimitsAndWeightsAreRefusedByNearest) {
  const auto p = makeRv6sl<double>();
  const auto limits0 = makeRv6slLimits<double>();
  const JointVector<double> q = (JointVector<double>() << 0.1, 0.5, 1.0, 0.2, 0.7, -0.3).finished();
  Isometry3d T;
  OpwSolutions<double> sol;
  ASSERT_EQ(forward(p, q, T), Status::kOk);
  ASSERT_EQ(inverse(p, T, q, sol), Status::kOk);
  JointVector<double> out = JointVector<double>::Constant(7.0);
  const JointWeights<double, 6> w0 = JointWeights<double, 6>::Ones();
  expectEveryFieldRefused<JointLimits<double, 6>>(
      limits0, limitFields<6>(), [&](const JointLimits<double, 6>& l) { return nearest(sol, l, q, w0, out); },
      [&] { return (out.array() == 7.0).all(); }, "nearest limits");
  Fields<JointWeights<double, 6>> wf;
  for (int i = 0; i < 6; ++i) {
    wf.emplace_back("weights(" + std::to_string(i) + ")", [i](JointWeights<double, 6>& w) -> double& { return w(i); });
  }
  expectEveryFieldRefused<JointWeights<double, 6>>(
      w0, wf, [&](const JointWeights<double, 6>& w) { return nearest(sol, limits0, q, w, out); },
      [&] { return (out.array() == 7.0).all(); }, "nearest weights");
  JointLimits<double, 6> reversed = limits0;
  std::swap(reversed.lower(2), reversed.upper(2));
  EXPECT_EQ(nearest(sol, reversed, q, out), Status::kInvalidArgument);
  EXPECT_EQ(nearest(sol, limits0, q, (-w0).eval(), out), Status::kInvalidArgument);
  EXPECT_TRUE((out.array() == 7.0).all());
}

TEST(KinematicsEdges, NonFiniteInstrumentAndTrocarAreRefused) {
  const InstrumentParams<double> ip0;
  const Trocar<double> tr0;
  const InstrumentJoints<double> qi = (InstrumentJoints<double>() << 0.2, 0.3, -0.1, 0.4).finished();
  InstrumentFrames<double> fr0;
  ASSERT_EQ(forward(ip0, qi, fr0), Status::kOk);
  InstrumentFrames<double> fr;
  fr.T_mount_tip.matrix().setConstant(7.0);
  InstrumentJoints<double> qo = InstrumentJoints<double>::Constant(7.0);
  const auto ifields = instrumentFields();
  expectEveryFieldRefused<InstrumentParams<double>>(
      ip0, ifields, [&](const InstrumentParams<double>& p) { return forward(p, qi, fr); },
      [&] { return (fr.T_mount_tip.matrix().array() == 7.0).all(); }, "instrument forward");
  expectEveryFieldRefused<InstrumentParams<double>>(
      ip0, ifields, [&](const InstrumentParams<double>& p) { return inverse(p, fr0.T_mount_tip, 0.4, qo); },
      [&] { return (qo.array() == 7.0).all(); }, "instrument inverse");
  EXPECT_EQ(inverse(ip0, fr0.T_mount_tip, 0.4, qo, std::nan("")), Status::kNonFiniteInput);
  EXPECT_EQ(inverse(ip0, fr0.T_mount_tip, 0.4, qo, -1.0), Status::kInvalidArgument);

  // A reachable tip 0.12 m below the fulcrum, pointing down.
  Isometry3d tip = Isometry3d::Identity();
  tip.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  tip.translation() = Eigen::Vector3d(0.01, 0.02, -0.12);
  RcmSolution<double> rcm0;
  ASSERT_EQ(solveRcm(tr0, ip0, tip, rcm0), Status::kOk);
  RcmSolution<double> rcm;
  rcm.depth = 7.0;
  expectEveryFieldRefused<InstrumentParams<double>>(
      ip0, ifields, [&](const InstrumentParams<double>& p) { return solveRcm(tr0, p, tip, rcm); },
      [&] { return rcm.depth == 7.0; }, "solveRcm instrument");
  expectEveryFieldRefused<Trocar<double>>(
      tr0, trocarFields(), [&](const Trocar<double>& t) { return solveRcm(t, ip0, tip, rcm); },
      [&] { return rcm.depth == 7.0; }, "solveRcm trocar");
  double err = 7.0;
  expectEveryFieldRefused<Trocar<double>>(
      tr0, trocarFields(), [&](const Trocar<double>& t) { return fulcrumError(t, Isometry3d::Identity(), err); },
      [&] { return err == 7.0; }, "fulcrumError");
  Trocar<double> negative = tr0;
  negative.min_depth = -0.01;
  EXPECT_EQ(solveRcm(negative, ip0, tip, rcm), Status::kInvalidArgument);
  InstrumentParams<double> reversed = ip0;
  std::swap(reversed.limits.lower(1), reversed.limits.upper(1));
  EXPECT_EQ(solveRcm(tr0, reversed, tip, rcm), Status::kInvalidArgument);
  EXPECT_EQ(rcm.depth, 7.0);
}

TEST(KinematicsEdges, NonFiniteChainsLimitsAndOptionsAreRefusedByTheDhFunctions) {
  const DhChain<double, 6> c0 = makeRv6slDh<double>();
  const auto limits = makeRv6slLimits<double>();
  const JointVector<double> q = (JointVector<double>() << 0.1, 0.5, 1.0, 0.2, 0.7, -0.3).finished();
  Isometry3d target;
  ASSERT_EQ(forward(c0, q, target), Status::kOk);
  using C = DhChain<double, 6>;
  Fields<C> cf;
  for (int i = 0; i < 6; ++i) {
    const std::string j = "joints[" + std::to_string(i) + "].";
    cf.emplace_back(j + "a", [i](C& c) -> double& { return c.joints[i].a; });
    cf.emplace_back(j + "alpha", [i](C& c) -> double& { return c.joints[i].alpha; });
    cf.emplace_back(j + "d", [i](C& c) -> double& { return c.joints[i].d; });
    cf.emplace_back(j + "theta_offset", [i](C& c) -> double& { return c.joints[i].theta_offset; });
  }
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 4; ++k) {
      const std::string e = "(" + std::to_string(r) + "," + std::to_string(k) + ")";
      cf.emplace_back("T_base_link0" + e, [r, k](C& c) -> double& { return c.T_base_link0.matrix()(r, k); });
      cf.emplace_back("T_linkN_tool" + e, [r, k](C& c) -> double& { return c.T_linkN_tool.matrix()(r, k); });
    }
  }
  Isometry3d T;
  T.matrix().setConstant(7.0);
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Constant(7.0);
  JointVector<double> out = JointVector<double>::Constant(7.0);
  expectEveryFieldRefused<C>(
      c0, cf, [&](const C& c) { return forward(c, q, T); }, [&] { return (T.matrix().array() == 7.0).all(); },
      "DH forward");
  expectEveryFieldRefused<C>(
      c0, cf, [&](const C& c) { return jacobian(c, q, J); }, [&] { return (J.array() == 7.0).all(); }, "DH jacobian");
  expectEveryFieldRefused<C>(
      c0, cf, [&](const C& c) { return inverseDls(c, limits, target, q, out); },
      [&] { return (out.array() == 7.0).all(); }, "inverseDls chain");
  expectEveryFieldRefused<JointLimits<double, 6>>(
      limits, limitFields<6>(), [&](const JointLimits<double, 6>& l) { return inverseDls(c0, l, target, q, out); },
      [&] { return (out.array() == 7.0).all(); }, "inverseDls limits");
  using O = DlsOptions<double>;
  const Fields<O> of = {{"position_tolerance", [](O& o) -> double& { return o.position_tolerance; }},
                        {"rotation_tolerance", [](O& o) -> double& { return o.rotation_tolerance; }},
                        {"damping", [](O& o) -> double& { return o.damping; }},
                        {"max_step", [](O& o) -> double& { return o.max_step; }}};
  expectEveryFieldRefused<O>(
      O{}, of, [&](const O& o) { return inverseDls(c0, limits, target, q, out, o); },
      [&] { return (out.array() == 7.0).all(); }, "inverseDls options");
  O negative;
  negative.max_step = 0;
  EXPECT_EQ(inverseDls(c0, limits, target, q, out, negative), Status::kInvalidArgument);
  negative = O{};
  negative.max_iterations = -1;
  EXPECT_EQ(inverseDls(c0, limits, target, q, out, negative), Status::kInvalidArgument);
  EXPECT_TRUE((out.array() == 7.0).all());
}

}  // namespace
}  // namespace fulcrum::kinematics
