// Reflector and pole extraction (see landmark_extractor.hpp).
#include "navigation/perception/landmark_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Dense>

namespace bisnav {
namespace {

struct Cluster {
  std::size_t first = 0, last = 0;  // inclusive beam indices
  std::vector<Vec2> pts;            // laser frame
};

Vec2 beamPoint(const LaserScan& s, std::size_t i) {
  const double a = s.angle(i);
  return {s.ranges[i] * std::cos(a), s.ranges[i] * std::sin(a)};
}

std::size_t countValid(const LaserScan& s) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.size(); ++i) n += s.valid(i) ? 1 : 0;
  return n;
}

// Covariance of a fitted centre: range noise through the fit (rows = unit vectors from the centre to
// the points), plus the angular quantisation of the beams as tangential information, floored.
// Quantisation: the centre's tangential offset from the nearest beam is uniform in +-h with h = half
// the beam spacing at that range, but a beam can only return from the cylinder if it passes within
// `radius` of the centre, so h <= radius (a far single-beam reflector is off by at most its radius,
// not by half the beam spacing: measured on carpark_slam_mapping, tangential rms 2.8-2.9 cm from 15
// to 55 m for 5 cm reflectors, docs/map-building.md session 5); sigma = h / sqrt(3).
Eigen::Matrix2d centreCovariance(const std::vector<Vec2>& pts, const Vec2& c, const LaserScan& s,
                                 const ExtractorOptions& opt, double radius) {
  Eigen::Matrix2d info = Eigen::Matrix2d::Zero();
  const double sr2 = opt.range_sigma * opt.range_sigma;
  for (const auto& p : pts) {
    Vec2 u = p - c;
    const double n = u.norm();
    if (n > 1e-9) u /= n;
    info += u * u.transpose() / sr2;
  }
  const double range = c.norm();
  const Vec2 tangent = range > 1e-9 ? Vec2(-c.y() / range, c.x() / range) : Vec2(0, 1);
  const double half_width = range * std::abs(s.angle_increment) * 0.5;
  const double st = opt.bound_quantisation_by_radius
                        ? std::max(std::min(half_width, radius) / std::sqrt(3.0), opt.min_sigma)
                        : std::max(half_width, opt.min_sigma);
  info += tangent * tangent.transpose() / (st * st);
  Eigen::Matrix2d cov = info.inverse();
  const double floor2 = opt.min_sigma * opt.min_sigma;
  cov += Eigen::Matrix2d::Identity() * floor2;
  return cov;
}

ExtractedLandmark toVehicle(const LaserScan& s, const Vec2& c_laser, const Eigen::Matrix2d& cov_laser,
                            double radius, int beams, double rms, LandmarkKind kind) {
  ExtractedLandmark lm;
  lm.centre = s.vehicle_from_laser * c_laser;
  const double ct = std::cos(s.vehicle_from_laser.theta), st = std::sin(s.vehicle_from_laser.theta);
  Eigen::Matrix2d R;
  R << ct, -st, st, ct;
  lm.covariance = R * cov_laser * R.transpose();
  lm.radius = radius;
  lm.beams = beams;
  lm.fit_rms = rms;
  lm.kind = kind;
  return lm;
}

// An empty result with the scan's beam counts; an error when no beam is valid.
Result<ExtractionResult> withBeamCounts(const LaserScan& scan) {
  ExtractionResult out;
  out.stats.beams = scan.size();
  out.stats.valid_beams = countValid(scan);
  if (out.stats.valid_beams == 0) {
    return makeError(ErrorCode::kInvalidArgument,
                     "scan has zero valid beams (" + std::to_string(scan.size()) +
                         " beams, all NaN or outside [range_min, range_max])");
  }
  return out;
}

}  // namespace

bool fitCircleKnownRadius(const std::vector<Vec2>& pts, double r, const Vec2& viewpoint, Vec2& centre,
                          double& rms) {
  if (pts.empty()) return false;
  Vec2 mean = Vec2::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Vec2 dir = mean - viewpoint;
  if (dir.norm() < 1e-9) return false;
  dir.normalize();
  Vec2 c = mean + r * dir;  // the visible arc is on the near side: the centre lies behind it
  if (pts.size() >= 2) {
    for (int it = 0; it < 15; ++it) {
      Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
      Vec2 Jtr = Vec2::Zero();
      for (const auto& p : pts) {
        Vec2 d = c - p;
        const double n = d.norm();
        if (n < 1e-9) continue;
        const Vec2 J = d / n;
        const double res = n - r;
        JtJ += J * J.transpose();
        Jtr += J * res;
      }
      // Weak prior on the initial radial placement keeps the 1-2-point problem well posed.
      JtJ += Eigen::Matrix2d::Identity() * 1e-3;
      const Vec2 step = -JtJ.ldlt().solve(Jtr);
      if (!step.allFinite()) return false;
      c += step;
      if (step.norm() < 1e-7) break;
    }
  }
  // The centre must stay on the far side of the points.
  if ((c - viewpoint).norm() < (mean - viewpoint).norm()) return false;
  double ss = 0.0;
  for (const auto& p : pts) {
    const double e = (p - c).norm() - r;
    ss += e * e;
  }
  rms = std::sqrt(ss / static_cast<double>(pts.size()));
  centre = c;
  return std::isfinite(rms);
}

bool fitCircleFree(const std::vector<Vec2>& pts, Vec2& centre, double& radius, double& rms) {
  const std::size_t n = pts.size();
  if (n < 3) return false;
  // Kasa algebraic fit: x^2 + y^2 + D x + E y + F = 0.
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  for (std::size_t i = 0; i < n; ++i) {
    A(static_cast<Eigen::Index>(i), 0) = pts[i].x();
    A(static_cast<Eigen::Index>(i), 1) = pts[i].y();
    A(static_cast<Eigen::Index>(i), 2) = 1.0;
    b(static_cast<Eigen::Index>(i)) = -(pts[i].squaredNorm());
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
  Vec2 c(-s(0) / 2, -s(1) / 2);
  double r2 = c.squaredNorm() - s(2);
  if (!(r2 > 0) || !c.allFinite()) return false;
  double r = std::sqrt(r2);
  // Geometric refinement (Gauss-Newton on |p - c| - r).
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const auto& p : pts) {
      Vec2 d = c - p;
      const double dn = d.norm();
      if (dn < 1e-9) continue;
      Eigen::Vector3d J(d.x() / dn, d.y() / dn, -1.0);
      JtJ += J * J.transpose();
      Jtr += J * (dn - r);
    }
    JtJ.diagonal().array() += 1e-9;
    const Eigen::Vector3d step = -JtJ.ldlt().solve(Jtr);
    if (!step.allFinite()) return false;
    c += step.head<2>();
    r += step(2);
    if (step.norm() < 1e-8) break;
  }
  double ss = 0.0;
  for (const auto& p : pts) {
    const double e = (p - c).norm() - r;
    ss += e * e;
  }
  rms = std::sqrt(ss / static_cast<double>(n));
  centre = c;
  radius = r;
  return std::isfinite(rms) && r > 0;
}

Result<ExtractionResult> extractReflectors(const LaserScan& scan, const ExtractorOptions& opt) {
  if (scan.intensities.size() != scan.ranges.size()) {
    return makeError(ErrorCode::kInvalidArgument,
                     "reflector extraction needs one intensity per beam: " +
                         std::to_string(scan.intensities.size()) + " intensities for " +
                         std::to_string(scan.ranges.size()) + " ranges");
  }
  Result<ExtractionResult> counted = withBeamCounts(scan);
  if (!counted.ok()) return counted;
  ExtractionResult out = std::move(counted.value());
  auto bright = [&](std::size_t i) {
    return scan.valid(i) && std::isfinite(scan.intensities[i]) && scan.intensities[i] >= opt.intensity_threshold;
  };
  std::vector<Cluster> clusters;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!bright(i)) continue;
    const Vec2 p = beamPoint(scan, i);
    if (!clusters.empty() && clusters.back().last + 1 == i &&
        (clusters.back().pts.back() - p).norm() <= opt.cluster_gap_m) {
      clusters.back().last = i;
      clusters.back().pts.push_back(p);
    } else {
      clusters.push_back(Cluster{i, i, {p}});
    }
  }
  const double r = opt.reflector_radius;
  for (const auto& cl : clusters) {
    ++out.stats.clusters;
    const double extent = (cl.pts.front() - cl.pts.back()).norm();
    if (extent > 2.0 * r + 3.0 * opt.range_sigma + 0.02) {
      ++out.stats.rejected_wide;
      continue;
    }
    // Cut by the scan border, or by a nearer object in front of a neighbouring beam (occluded part).
    const double cl_range = cl.pts[cl.pts.size() / 2].norm();
    bool truncated = cl.first == 0 || cl.last + 1 >= scan.size();
    for (std::size_t nb : {cl.first == 0 ? cl.first : cl.first - 1, cl.last + 1}) {
      if (truncated || nb >= scan.size() || (nb >= cl.first && nb <= cl.last)) continue;
      if (scan.valid(nb) && scan.ranges[nb] < cl_range - r - 2.0 * opt.range_sigma) truncated = true;
    }
    if (truncated) {
      ++out.stats.rejected_truncated;
      continue;
    }
    Vec2 c;
    double rms = 0.0;
    if (!fitCircleKnownRadius(cl.pts, r, Vec2::Zero(), c, rms) || rms > opt.max_fit_rms) {
      ++out.stats.rejected_fit;
      continue;
    }
    if (cl.pts.size() == 1 && opt.single_beam_mean_depth) {
      // One beam: it hit the cylinder at an unknown tangential offset u, uniform in +-r, i.e. at
      // depth sqrt(r^2 - u^2) in front of the centre, not r: the mean depth is r pi / 4.
      const Vec2 dir = cl.pts.front().normalized();
      c = cl.pts.front() + r * (std::acos(-1.0) / 4.0) * dir;
    }
    out.landmarks.push_back(toVehicle(scan, c, centreCovariance(cl.pts, c, scan, opt, r), r,
                                      static_cast<int>(cl.pts.size()), rms, LandmarkKind::kReflector));
  }
  return out;
}

Result<ExtractionResult> extractPoles(const LaserScan& scan, const ExtractorOptions& opt) {
  Result<ExtractionResult> counted = withBeamCounts(scan);
  if (!counted.ok()) return counted;
  ExtractionResult out = std::move(counted.value());
  std::vector<Cluster> clusters;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.valid(i)) continue;
    const Vec2 p = beamPoint(scan, i);
    const double gap = std::max(opt.cluster_gap_m, 3.0 * p.norm() * std::abs(scan.angle_increment));
    if (!clusters.empty() && clusters.back().last + 1 == i && (clusters.back().pts.back() - p).norm() <= gap) {
      clusters.back().last = i;
      clusters.back().pts.push_back(p);
    } else {
      clusters.push_back(Cluster{i, i, {p}});
    }
  }
  for (const auto& cl : clusters) {
    if (static_cast<int>(cl.pts.size()) < opt.pole_min_beams) continue;
    ++out.stats.clusters;
    const double extent = (cl.pts.front() - cl.pts.back()).norm();
    if (extent > 2.0 * opt.pole_max_radius) {
      ++out.stats.rejected_wide;
      continue;
    }
    if (cl.first == 0 || cl.last + 1 >= scan.size()) {
      ++out.stats.rejected_truncated;
      continue;
    }
    double min_range = 1e18;
    for (const auto& p : cl.pts) min_range = std::min(min_range, p.norm());
    bool isolated = true;
    for (std::size_t nb : {cl.first - 1, cl.last + 1}) {
      if (scan.valid(nb) && scan.ranges[nb] < min_range + opt.pole_depth_jump) isolated = false;
    }
    if (!isolated) {
      ++out.stats.rejected_truncated;
      continue;
    }
    Vec2 c;
    double radius = 0.0, rms = 0.0;
    if (!fitCircleFree(cl.pts, c, radius, rms) || radius < opt.pole_min_radius || radius > opt.pole_max_radius ||
        rms > opt.max_fit_rms || c.norm() < min_range) {
      ++out.stats.rejected_fit;
      continue;
    }
    out.landmarks.push_back(toVehicle(scan, c, centreCovariance(cl.pts, c, scan, opt, radius), radius,
                                      static_cast<int>(cl.pts.size()), rms, LandmarkKind::kPole));
  }
  return out;
}

}  // namespace bisnav
