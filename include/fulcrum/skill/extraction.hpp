/// @file
/// Extraction per tasklet kind ([Paper] §3.1.1): each recognised segment is reduced to what its
/// tasklet's executor needs — linear: start and end poses; 2D: the waypoints in their plane (the
/// total-least-squares plane by default, eq. (7)'s z = ax + by + c on request; both reject a segment
/// whose points lie farther from the plane than a threshold); force-restricted: also the largest
/// force vector; synchronized: the similarity of eq. (8)–(12) onto the reference tasklet's path,
/// fitted by `Eigen::umeyama` on both paths resampled to equal counts, mirrored fits rejected.
/// Setup-time code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/report.hpp"
#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/skill/segmenter.hpp"
#include "fulcrum/skill/smoothing.hpp"
#include "fulcrum/trajectory/planar_spline_motion.hpp"
#include "fulcrum/trajectory/synchronized_motion.hpp"

namespace fulcrum::skill {

/// How 2D segments get their plane.
enum class PlaneFitMethod : std::uint8_t {
  kOrthogonal,  ///< total least squares: distances normal to the plane (any orientation)
  kVertical,    ///< eq. (7): z = ax + by + c, vertical distances (cannot represent planes ∥ z)
};

/// A fitted plane and its residual.
struct PlaneFit {
  trajectory::Plane<double> plane;  ///< origin, in-plane axes
  double rms = 0.0;                 ///< root mean square distance of the points from it [m]
  core::Report report;              ///< `kOk`; else the fit is undefined (`kInvalidArgument`: too few points, `kRankDeficient`: degenerate)
};

/// The total-least-squares plane of a point set (`trajectory::fitPlane`) and its RMS distance.
/// @param points ≥ 3 points [m]
[[nodiscard]] inline PlaneFit fitPlaneOrthogonal(const std::vector<Eigen::Vector3d>& points) {
  PlaneFit f;
  if (points.size() < 3) {
    f.report = core::Report::failure(Status::kInvalidArgument, "needs at least 3 points");
    return f;
  }
  try {
    f.plane = trajectory::fitPlane(points);
  } catch (const InvalidInput& e) {
    f.report = core::Report::failure(Status::kRankDeficient, e.what());
    return f;
  }
  const Eigen::Vector3d n = f.plane.normal();
  double s = 0.0;
  for (const Eigen::Vector3d& p : points) s += std::pow(n.dot(p - f.plane.origin), 2);
  f.rms = std::sqrt(s / static_cast<double>(points.size()));
  f.report = core::Report::success();
  return f;
}

/// Eq. (7): the plane z = ax + by + c minimising the squared vertical distances; `rms` is their RMS.
/// @param points ≥ 3 points [m]
[[nodiscard]] inline PlaneFit fitPlaneVertical(const std::vector<Eigen::Vector3d>& points) {
  PlaneFit f;
  const auto n = static_cast<Eigen::Index>(points.size());
  if (n < 3) {
    f.report = core::Report::failure(Status::kInvalidArgument, "needs at least 3 points");
    return f;
  }
  Eigen::MatrixX3d M(n, 3);
  Eigen::VectorXd z(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = points[static_cast<std::size_t>(i)];
    M.row(i) << p.x(), p.y(), 1.0;
    z(i) = p.z();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixX3d> qr(M);
  if (qr.rank() < 3) {
    f.report = core::Report::failure(Status::kRankDeficient, "eq. (7) cannot represent a plane parallel to z (the points' xy projection is a line)");
    return f;
  }
  const Eigen::Vector3d abc = qr.solve(z);
  f.rms = std::sqrt((M * abc - z).squaredNorm() / static_cast<double>(n));
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) c += p;
  c /= static_cast<double>(n);
  f.plane.origin = Eigen::Vector3d(c.x(), c.y(), abc(0) * c.x() + abc(1) * c.y() + abc(2));
  const Eigen::Vector3d normal = Eigen::Vector3d(abc(0), abc(1), -1.0).normalized();
  f.plane.x = normal.unitOrthogonal();
  f.plane.y = normal.cross(f.plane.x);
  f.report = core::Report::success();
  return f;
}

/// A similarity fit x_follower ≈ scale·R·x_reference + t (eq. 8–12).
struct SimilarityFit {
  double scale = 1.0;                               ///< f of eq. (10)
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< rotation of eq. (11)
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      ///< translation of eq. (12) [m]
  double rms = 0.0;                                 ///< residual RMS [m]
  /// The point sets are mirror images: a reflection fits them markedly better than any rotation
  /// (only decidable for non-planar sets: a planar set's mirror image is also a rotated copy).
  bool mirrored = false;
  /// The map as the synchronized primitive takes it.
  [[nodiscard]] trajectory::AffineMap<double> map() const { return {scale * R, t}; }
};

/// Fits the similarity of eq. (8)–(12) with `Eigen::umeyama` (which returns a proper rotation).
/// @param reference the reference path's points [m]
/// @param follower the follower's points, as many, in corresponding order [m]
/// @throws InvalidInput for fewer than 3 or unequal counts, non-finite points, or a degenerate
///         reference (all points coincide)
[[nodiscard]] inline SimilarityFit fitSimilarity(const std::vector<Eigen::Vector3d>& reference,
                                                 const std::vector<Eigen::Vector3d>& follower) {
  const auto n = static_cast<Eigen::Index>(reference.size());
  if (n < 3 || follower.size() != reference.size())
    throw InvalidInput("fitSimilarity", "needs two sets of ≥ 3 corresponding points");
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    src.col(i) = reference[static_cast<std::size_t>(i)];
    dst.col(i) = follower[static_cast<std::size_t>(i)];
  }
  if (!src.allFinite() || !dst.allFinite()) throw InvalidInput("fitSimilarity", "points are not finite");
  const Eigen::Vector3d ms = src.rowwise().mean(), md = dst.rowwise().mean();
  const Eigen::Matrix3Xd cs = src.colwise() - ms, cd = dst.colwise() - md;
  if (!(cs.squaredNorm() > 0.0)) throw InvalidInput("fitSimilarity", "the reference points coincide");
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
  SimilarityFit f;
  f.scale = T.topLeftCorner<3, 3>().col(0).norm();
  f.R = T.topLeftCorner<3, 3>() / f.scale;
  f.t = T.topRightCorner<3, 1>();
  f.rms = std::sqrt(((f.scale * f.R * src).colwise() + f.t - dst).squaredNorm() / static_cast<double>(n));
  // Mirror test on the cross-covariance: det(UVᵀ) < 0 with a significant third singular value.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cd * cs.transpose(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  // (a planar set with noise has sv(2)/sv(0) ≈ (noise / spread)², about 1e-5 for 0.1 mm over 2 cm)
  f.mirrored = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 && sv(2) > 1e-3 * sv(0);
  return f;
}

/// Extraction settings.
struct ExtractionOptions {
  SmoothingOptions smoothing;                              ///< the breakpoint-preserving smoothing
  PlaneFitMethod plane_fit = PlaneFitMethod::kOrthogonal;  ///< how 2D segments get their plane
  double max_plane_rms = 1.0e-3;  ///< a 2D segment farther than this (RMS) from its plane is rejected [m]
  double waypoints_per_second = 10.0;  ///< 2D waypoint density (6–60 per segment)
  int sync_samples = 50;               ///< both paths resampled to this many points for the similarity
  double max_sync_rms = 1.5e-3;        ///< a synchronized segment whose fit leaves more is rejected [m]
};

/// An extracted primitive: what its tasklet's executor needs, in world (or, in a knowledge base, the
/// anchor object's) coordinates.
struct Primitive {
  std::string tasklet;                                      ///< tasklet name
  std::string track;                                        ///< arm
  task::TaskletKind kind = task::TaskletKind::kLinear;      ///< kind
  double duration = 0.0;                                    ///< demonstrated duration [s]
  bool gripper_closed = false;                              ///< gripper state during the motion
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();  ///< start pose
  Eigen::Isometry3d end = Eigen::Isometry3d::Identity();    ///< end pose
  std::vector<Eigen::Vector3d> waypoints;  ///< 2D: the path, first = start, last = end, all in `plane` [m]
  trajectory::Plane<double> plane;         ///< 2D: the plane (contains start and end)
  Eigen::Vector3d max_force = Eigen::Vector3d::Zero();  ///< force: the largest recorded force [N]
  std::string reference;                                ///< sync: the tasklet it follows
  trajectory::AffineMap<double> map;                    ///< sync: follower = map(reference) (eq. 8)
  double fit_rms = 0.0;                                 ///< 2D: plane RMS; sync: similarity RMS [m]

  /// The primitive moved rigidly by T (positions, orientations, plane, force direction, map conjugated).
  /// @param T a rigid transform
  [[nodiscard]] Primitive transformed(const Eigen::Isometry3d& T) const {
    Primitive p = *this;
    p.start = T * start;
    p.end = T * end;
    for (Eigen::Vector3d& w : p.waypoints) w = T * w;
    p.plane.origin = T * plane.origin;
    p.plane.x = T.linear() * plane.x;
    p.plane.y = T.linear() * plane.y;
    p.max_force = T.linear() * max_force;
    // x ↦ T·(A·T⁻¹x + t) = (R A Rᵀ) x + R t + p_T − R A Rᵀ p_T
    const Eigen::Matrix3d R = T.linear();
    p.map.A = R * map.A * R.transpose();
    p.map.t = R * map.t + T.translation() - p.map.A * T.translation();
    return p;
  }
};

/// What extraction produced.
struct ExtractionResult {
  core::Report report;                  ///< `kOk`: every segment was reduced; else the first rejection
  std::vector<Primitive> primitives;    ///< per segment, in the segmentation's order
  std::vector<std::string> rejections;  ///< per rejected segment: tasklet and reason
  std::vector<SmoothedPath> paths;      ///< per task track: the smoothed path
};

namespace detail {

/// Samples the smoothed path at `count` ≥ 2 equally spaced times over [t0, t1].
inline std::vector<Eigen::Vector3d> resample(const SmoothedPath& path, double t0, double t1, int count) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) pts.push_back(path.position(t0 + (t1 - t0) * i / (count - 1)));
  return pts;
}

inline Eigen::Isometry3d poseAt(const SmoothedPath& path, const io::ArmTrack& arm, std::size_t sample) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = arm.orientation[sample].normalized().toRotationMatrix();
  T.translation() = path.position(arm.time[sample]);
  return T;
}

}  // namespace detail

/// Reduces every segment of an accepted segmentation to its primitive.
/// @param demo the demonstration that was segmented
/// @param seg an accepted `TaskAutomaton::run` result on it
/// @param task the task (for the synchronized tasklets' references)
/// @param options fits and thresholds
/// @return accepted, or the rejected segments with their reasons (all of them)
/// @throws InvalidInput for a segmentation that was not accepted
[[nodiscard]] inline ExtractionResult extractPrimitives(const io::Demonstration& demo,
                                                        const SegmentationResult& seg, const task::Task& task,
                                                        const ExtractionOptions& options = {}) {
  if (!seg.report.ok()) throw InvalidInput("extractPrimitives", "the segmentation was rejected: " + seg.report.reason);
  ExtractionResult res;
  res.report = core::Report::success();
  // One smoothed path per arm, its breakpoints at the arm's events.
  std::vector<std::string> tracks;
  for (const Segment& s : seg.segments)
    if (std::find(tracks.begin(), tracks.end(), s.track) == tracks.end()) tracks.push_back(s.track);
  std::vector<const io::ArmTrack*> arms;
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    const io::ArmTrack* arm = demo.arm(tracks[k]);
    if (arm == nullptr) throw InvalidInput("extractPrimitives", "no recording of arm '" + tracks[k] + "'");
    arms.push_back(arm);
    // The breakpoints: the events the automaton consumed on this arm.
    const auto e = std::find(seg.tracks.begin(), seg.tracks.end(), tracks[k]);
    const std::vector<Event> none;
    const std::vector<Event>& ev =
        e == seg.tracks.end() ? none : seg.events[static_cast<std::size_t>(e - seg.tracks.begin())];
    res.paths.push_back(
        smoothWithBreakpoints(arm->time, arm->position, breakpointsOf(ev), options.smoothing));
  }
  const auto trackIndex = [&](const std::string& t) {
    return static_cast<std::size_t>(std::find(tracks.begin(), tracks.end(), t) - tracks.begin());
  };
  const auto reject = [&](const Segment& s, const std::string& why) {
    res.rejections.push_back("tasklet '" + s.tasklet + "' (arm " + s.track + "): " + why);
    if (res.report.ok()) res.report = core::Report::failure(Status::kInvalidArgument, res.rejections.back());
  };
  res.primitives.resize(seg.segments.size());
  // Non-synchronized first; the synchronized ones need their reference's segment.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < seg.segments.size(); ++i) {
      const Segment& s = seg.segments[i];
      if ((s.kind == task::TaskletKind::kSynchronized) != (pass == 1)) continue;
      const std::size_t k = trackIndex(s.track);
      const io::ArmTrack& arm = *arms[k];
      const SmoothedPath& path = res.paths[k];
      Primitive& p = res.primitives[i];
      p.tasklet = s.tasklet;
      p.track = s.track;
      p.kind = s.kind;
      p.duration = s.end_time - s.start_time;
      p.gripper_closed = s.gripper_closed;
      p.start = detail::poseAt(path, arm, s.range.begin);
      p.end = detail::poseAt(path, arm, s.range.end - 1);
      switch (s.kind) {
        case task::TaskletKind::kLinear:
          break;
        case task::TaskletKind::kForceRestricted:
          if (arm.hasForce()) {
            for (std::size_t j = s.range.begin; j < s.range.end; ++j)
              if (arm.force[j].norm() > p.max_force.norm()) p.max_force = arm.force[j];
          }
          break;
        case task::TaskletKind::kPlanar: {
          const int count =
              std::clamp(static_cast<int>(std::lround(p.duration * options.waypoints_per_second)), 6, 60);
          std::vector<Eigen::Vector3d> pts = detail::resample(path, s.start_time, s.end_time, count + 1);
          const PlaneFit fit = options.plane_fit == PlaneFitMethod::kOrthogonal ? fitPlaneOrthogonal(pts)
                                                                                : fitPlaneVertical(pts);
          if (!fit.report.ok()) {
            reject(s, "no plane: " + fit.report.reason);
            break;
          }
          // The plane through the start that also contains the end: tilt the normal about the
          // start–end chord, so that the primitive starts and ends exactly where the segment does.
          Eigen::Vector3d nrm = fit.plane.normal();
          const Eigen::Vector3d chord = pts.back() - pts.front();
          Eigen::Vector3d x = fit.plane.x;
          if (chord.norm() > 1e-6) {
            x = chord.normalized();
            nrm = (nrm - nrm.dot(x) * x).normalized();
          }
          p.plane.origin = pts.front();
          p.plane.x = (x - x.dot(nrm) * nrm).normalized();
          p.plane.y = nrm.cross(p.plane.x);
          double s2 = 0.0;
          for (const Eigen::Vector3d& q : pts) s2 += std::pow(nrm.dot(q - p.plane.origin), 2);
          p.fit_rms = std::max(fit.rms, std::sqrt(s2 / static_cast<double>(pts.size())));
          if (p.fit_rms > options.max_plane_rms) {
            char b[160];
            std::snprintf(b, sizeof b, "not planar: RMS distance %.2f mm from the %s plane (limit %.2f mm)",
                          p.fit_rms * 1e3,
                          options.plane_fit == PlaneFitMethod::kOrthogonal ? "orthogonal" : "eq. (7)",
                          options.max_plane_rms * 1e3);
            reject(s, b);
            break;
          }
          for (Eigen::Vector3d& q : pts) q -= nrm.dot(q - p.plane.origin) * nrm;
          p.waypoints = std::move(pts);
          p.start.translation() = p.waypoints.front();
          p.end.translation() = p.waypoints.back();
          break;
        }
        case task::TaskletKind::kSynchronized: {
          const int ti = task.find(s.tasklet);
          const std::string ref =
              ti >= 0 ? task.tasklets[static_cast<std::size_t>(ti)].reference : std::string();
          const auto r = std::find_if(seg.segments.begin(), seg.segments.end(),
                                      [&](const Segment& x) { return x.tasklet == ref; });
          if (r == seg.segments.end()) {
            reject(s, "its reference '" + ref + "' was not segmented");
            break;
          }
          p.reference = ref;
          const SmoothedPath& rpath = res.paths[trackIndex(r->track)];
          // Synchronized tasklets move together: both paths are sampled at the same times, over the
          // union of the two segments (their dwell boundaries differ by a few samples: a scaled copy
          // of a path stays within the dwell radius for a different time).
          const double t0 = std::min(r->start_time, s.start_time), t1 = std::max(r->end_time, s.end_time);
          const std::vector<Eigen::Vector3d> a = detail::resample(rpath, t0, t1, options.sync_samples);
          const std::vector<Eigen::Vector3d> b = detail::resample(path, t0, t1, options.sync_samples);
          SimilarityFit fit;
          try {
            fit = fitSimilarity(a, b);
          } catch (const InvalidInput& e) {
            reject(s, e.what());
            break;
          }
          p.map = fit.map();
          p.fit_rms = fit.rms;
          if (fit.mirrored) {
            reject(s, "it mirrors its reference '" + ref + "' (a reflection fits, no rotation does)");
          } else if (fit.rms > options.max_sync_rms) {
            char b2[160];
            std::snprintf(b2, sizeof b2, "does not follow '%s' by a similarity: RMS %.2f mm (limit %.2f mm)",
                          ref.c_str(), fit.rms * 1e3, options.max_sync_rms * 1e3);
            reject(s, b2);
          }
          break;
        }
      }
    }
  }
  return res;
}

}  // namespace fulcrum::skill
