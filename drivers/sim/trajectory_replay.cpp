#include "drivers/sim/trajectory_replay.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <tuple>

#include "drivers/sim/geometry.hpp"

namespace bisnav::sim {
namespace {

struct Row {
  int id;
  double t;
  Vec2 p;
  std::size_t line;
};

Error bad(const std::string& name, std::size_t line, const std::string& what) {
  return makeError(ErrorCode::kParse, name + ":" + std::to_string(line) + ": " + what);
}

bool parseDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(*v);
}

Result<std::string> readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::kNotFound, "cannot open pedestrian file '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result<TrajectorySet> assemble(std::vector<Row> rows, const std::string& name) {
  if (rows.empty()) return makeError(ErrorCode::kParse, name + ": no pedestrian rows");
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return std::tie(a.id, a.t) < std::tie(b.id, b.t); });
  TrajectorySet set;
  set.source = name;
  set.rows = rows.size();
  set.t_first = rows.front().t;
  set.t_last = rows.front().t;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    if (i > 0 && rows[i - 1].id == r.id && rows[i - 1].t == r.t)
      return bad(name, std::max(r.line, rows[i - 1].line),
                 "duplicated row: pedestrian " + std::to_string(r.id) + " at the same frame as line " +
                     std::to_string(std::min(r.line, rows[i - 1].line)));
    set.tracks[r.id].push_back({r.t, r.p});
    set.t_first = std::min(set.t_first, r.t);
    set.t_last = std::max(set.t_last, r.t);
  }
  return set;
}

std::vector<std::string> splitWs(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  std::string w;
  while (ss >> w) out.push_back(w);
  return out;
}

std::vector<std::string> splitComma(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  for (auto& s : out) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.erase(s.begin());
  }
  return out;
}

int asId(double v, bool* ok) {
  *ok = std::abs(v - std::round(v)) < 1e-6 && std::abs(v) < 1e9;
  return static_cast<int>(std::lround(v));
}

}  // namespace

Result<TrajectorySet> parseEthUcy(const std::string& text, const std::string& name, double seconds_per_frame) {
  if (!(seconds_per_frame > 0.0 && seconds_per_frame < 10.0))
    return makeError(ErrorCode::kInvalidArgument, name + ": seconds_per_frame must be in (0, 10) s");
  std::vector<Row> rows;
  std::istringstream in(text);
  std::string line;
  std::size_t ln = 0;
  static const char* kCols[] = {"frame", "ped", "x", "y"};
  while (std::getline(in, line)) {
    ++ln;
    const auto f = splitWs(line);
    if (f.empty() || f[0][0] == '#') continue;
    if (f.size() != 4) return bad(name, ln, "expected 4 columns 'frame ped x y', found " + std::to_string(f.size()));
    double v[4];
    for (int c = 0; c < 4; ++c)
      if (!parseDouble(f[static_cast<std::size_t>(c)], &v[c]))
        return bad(name, ln, std::string("column ") + std::to_string(c + 1) + " (" + kCols[c] + ") is not a number: '" +
                                 f[static_cast<std::size_t>(c)] + "'");
    bool ok1, ok2;
    const int frame = asId(v[0], &ok1);
    const int id = asId(v[1], &ok2);
    if (!ok1 || frame < 0) return bad(name, ln, "column 1 (frame) must be a non-negative integer");
    if (!ok2) return bad(name, ln, "column 2 (ped) must be an integer");
    rows.push_back({id, frame * seconds_per_frame, Vec2(v[2], v[3]), ln});
  }
  return assemble(std::move(rows), name);
}

Result<TrajectorySet> parseVciCsv(const std::string& text, const std::string& name, double fps) {
  if (!(fps > 0.0 && fps < 1000.0)) return makeError(ErrorCode::kInvalidArgument, name + ": fps must be in (0, 1000)");
  std::istringstream in(text);
  std::string line;
  std::size_t ln = 0;
  int c_id = -1, c_frame = -1, c_x = -1, c_y = -1, c_label = -1;
  std::size_t ncols = 0;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    ++ln;
    if (line.empty() || line == "\r") continue;
    const auto f = splitComma(line);
    if (c_id < 0) {  // header
      for (std::size_t i = 0; i < f.size(); ++i) {
        const int ii = static_cast<int>(i);
        if (f[i] == "id") c_id = ii;
        else if (f[i] == "frame") c_frame = ii;
        else if (f[i] == "x_est") c_x = ii;
        else if (f[i] == "y_est") c_y = ii;
        else if (f[i] == "label") c_label = ii;
      }
      if (c_id < 0 || c_frame < 0 || c_x < 0 || c_y < 0)
        return bad(name, ln, "header must name the columns id, frame, x_est, y_est (found '" + line + "')");
      ncols = f.size();
      continue;
    }
    if (f.size() != ncols)
      return bad(name, ln, "expected " + std::to_string(ncols) + " columns, found " + std::to_string(f.size()));
    if (c_label >= 0 && f[static_cast<std::size_t>(c_label)] != "ped") continue;  // vehicles etc.
    double id_v, fr_v, x, y;
    const std::pair<int, double*> want[] = {{c_id, &id_v}, {c_frame, &fr_v}, {c_x, &x}, {c_y, &y}};
    static const char* kNames[] = {"id", "frame", "x_est", "y_est"};
    for (int k = 0; k < 4; ++k) {
      const auto col = static_cast<std::size_t>(want[k].first);
      if (!parseDouble(f[col], want[k].second))
        return bad(name, ln, std::string("column ") + std::to_string(col + 1) + " (" + kNames[k] + ") is not a number: '" + f[col] + "'");
    }
    bool ok1, ok2;
    const int id = asId(id_v, &ok1);
    const int frame = asId(fr_v, &ok2);
    if (!ok1) return bad(name, ln, "column " + std::to_string(c_id + 1) + " (id) must be an integer");
    if (!ok2 || frame < 0) return bad(name, ln, "column " + std::to_string(c_frame + 1) + " (frame) must be a non-negative integer");
    rows.push_back({id, frame / fps, Vec2(x, y), ln});
  }
  if (c_id < 0) return makeError(ErrorCode::kParse, name + ": empty file (no header)");
  return assemble(std::move(rows), name);
}

Result<TrajectorySet> loadEthUcy(const std::string& path, double seconds_per_frame) {
  auto text = readAll(path);
  if (!text) return text.error();
  return parseEthUcy(*text, path, seconds_per_frame);
}

Result<TrajectorySet> loadVciCsv(const std::string& path, double fps) {
  auto text = readAll(path);
  if (!text) return text.error();
  return parseVciCsv(*text, path, fps);
}

std::vector<double> sampleSpeeds(const TrajectorySet& set) {
  std::vector<double> out;
  for (const auto& [id, s] : set.tracks)
    for (std::size_t i = 1; i < s.size(); ++i) out.push_back((s[i].p - s[i - 1].p).norm() / (s[i].t - s[i - 1].t));
  return out;
}

namespace {

// Mean velocity over the first (from_end: last) second of samples; zero for a single sample.
Vec2 endVelocity(const std::vector<TrackSample>& s, bool from_end) {
  constexpr double kWindowS = 1.0;
  if (s.size() < 2) return Vec2::Zero();
  if (!from_end) {
    std::size_t k = 1;
    while (k + 1 < s.size() && s[k + 1].t - s.front().t <= kWindowS) ++k;
    return (s[k].p - s.front().p) / (s[k].t - s.front().t);
  }
  std::size_t k = s.size() - 2;
  while (k > 0 && s.back().t - s[k - 1].t <= kWindowS) --k;
  return (s.back().p - s[k].p) / (s.back().t - s[k].t);
}

}  // namespace

ReplayCrowd::ReplayCrowd(std::shared_ptr<const TrajectorySet> set, ReplayPlacement placement, int id_base)
    : set_(std::move(set)), place_(placement) {
  // Centre of the recording (for the walk direction of a track with no motion of its own).
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& [id, samples] : set_->tracks)
    for (const auto& q : samples) lo = lo.cwiseMin(q.p), hi = hi.cwiseMax(q.p);
  const Vec2 centre = set_->tracks.empty() ? Vec2::Zero() : Vec2(0.5 * (lo + hi));
  // A standing start or end (slower than this, sim m/s) walks at kReplayWalkPace instead.
  constexpr double kStandingSpeed = 0.2;
  const double ts = place_.time_scale;
  auto walkVelocity = [&](const std::vector<TrackSample>& s, bool exit) -> Vec2 {
    const Vec2 v = endVelocity(s, exit);
    if (v.norm() / ts >= kStandingSpeed) return v;
    Vec2 d = s.back().p - s.front().p;
    if (d.norm() < 0.3) d = exit ? Vec2(s.back().p - centre) : Vec2(centre - s.front().p);
    if (d.norm() < 1e-6) d = Vec2::UnitX();
    return d.normalized() * kReplayWalkPace * ts;  // file units
  };
  int k = 0;
  for (const auto& [id, samples] : set_->tracks)
    tracks_.push_back({id_base + k++, &samples, walkVelocity(samples, false), walkVelocity(samples, true), -1, {}});
  const double span = set_->t_last - set_->t_first;
  if (place_.loop && span > 0.0)
    slots_ = static_cast<int>(std::floor((place_.walk_in_s + place_.walk_out_s) / ts / span)) + 2;
}

bool ReplayCrowd::stateAt(const Track& tr, double tf, Vec2* p, Vec2* v) const {
  const auto& sm = *tr.samples;
  const double w_in = place_.walk_in_s / place_.time_scale, w_out = place_.walk_out_s / place_.time_scale;
  if (tf < sm.front().t - w_in || tf > sm.back().t + w_out) return false;
  if (tf < sm.front().t) {
    *v = tr.v_in;
    *p = sm.front().p - tr.v_in * (sm.front().t - tf);
  } else if (tf >= sm.back().t) {
    *v = w_out > 0.0 ? tr.v_out : Vec2::Zero();
    *p = sm.back().p + *v * (tf - sm.back().t);
  } else {
    const auto b = std::upper_bound(sm.begin(), sm.end(), tf, [](double x, const TrackSample& q) { return x < q.t; });
    const auto a = b - 1;
    *v = (b->p - a->p) / (b->t - a->t);
    *p = a->p + (tf - a->t) * *v;
  }
  return true;
}

void ReplayCrowd::step(double t, double /*dt*/, const World& /*world*/, const CarView& car,
                       const std::vector<Pedestrian>& /*others*/) {
  active_.clear();
  const double span = set_->t_last - set_->t_first;
  const bool loops = place_.loop && span > 0.0;
  const bool walks = place_.walk_in_s > 0.0 || place_.walk_out_s > 0.0;
  // File time of sim time t.
  const double tf = set_->t_first + (t - place_.time_offset) / place_.time_scale;
  const double c = std::cos(place_.rotation), s = std::sin(place_.rotation);
  const int n = static_cast<int>(tracks_.size());
  // Repetition r of track tr at its own file time tf_r.
  auto emit = [&](Track& tr, double tf_r, int r, int id) {
    Vec2 pf, vf;
    if (!stateAt(tr, tf_r, &pf, &vf)) return;
    vf /= place_.time_scale;
    Pedestrian p;
    p.id = id;
    p.radius = place_.radius;
    p.kind = PedestrianKind::kReplay;
    p.position = Vec2(place_.offset.x() + c * pf.x() - s * pf.y(), place_.offset.y() + s * pf.x() + c * pf.y());
    p.velocity = Vec2(c * vf.x() - s * vf.y(), s * vf.x() + c * vf.y());
    if (r > tr.started) {  // this repetition appears now
      tr.started = r;
      std::erase_if(tr.left_out, [&](int q) { return q <= r - slots_; });
      if (place_.spawn_clearance_m > 0.0 && car.footprint.size() >= 3 &&
          polygonCircleDistance(car.footprint, p.position, p.radius) < place_.spawn_clearance_m) {
        tr.left_out.push_back(r);
        ++left_out_;
      }
    }
    if (std::find(tr.left_out.begin(), tr.left_out.end(), r) != tr.left_out.end()) return;
    active_.push_back(p);
  };
  for (auto& tr : tracks_) {
    if (!loops) {
      emit(tr, tf, 0, tr.id);
    } else if (!walks) {  // one repetition at a time, restarting when the file ends
      const bool wrapped = tf > set_->t_last;
      emit(tr, wrapped ? set_->t_first + std::fmod(tf - set_->t_first, span) : tf,
           wrapped ? static_cast<int>(std::floor((tf - set_->t_first) / span)) : 0, tr.id);
    } else {  // every repetition r whose walk-in .. walk-out covers tf
      const double w_in = place_.walk_in_s / place_.time_scale, w_out = place_.walk_out_s / place_.time_scale;
      const auto& sm = *tr.samples;
      const int r_lo = std::max(0, static_cast<int>(std::ceil((tf - sm.back().t - w_out) / span)));
      const int r_hi = static_cast<int>(std::floor((tf - sm.front().t + w_in) / span));
      for (int r = r_lo; r <= r_hi; ++r) emit(tr, tf - r * span, r, tr.id + (r % slots_) * n);
    }
  }
}

void ReplayCrowd::appendActive(std::vector<Pedestrian>* out) const { out->insert(out->end(), active_.begin(), active_.end()); }

}  // namespace bisnav::sim
