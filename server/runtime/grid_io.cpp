// Occupancy-grid file formats (see grid_io.hpp).
#include "server/runtime/grid_io.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "server/runtime/yaml_view.hpp"

namespace bisnav {
namespace {

Error fileError(ErrorCode c, const std::string& file, int line, const std::string& msg) {
  return makeError(c, file + ":" + std::to_string(line) + ": " + msg, file + ":" + std::to_string(line));
}

bool endsWith(const std::string& s, const std::string& suf) {
  return s.size() >= suf.size() && std::equal(suf.rbegin(), suf.rend(), s.rbegin(),
                                              [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

}  // namespace

Result<OccupancyGrid> readRosMap(const std::string& yaml_path) {
  struct Meta { std::string image; double res, ox, oy, occ, fre; bool negate; };
  Result<Meta> meta = toResult([&] {
    const YamlView y = YamlView::loadFile(yaml_path);
    y.rejectUnknown({"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"});
    Meta m;
    m.image = y.string("image");
    m.res = y.number("resolution", 1e-4, 100.0);
    const std::vector<double> o = y.numbers("origin");
    if (o.size() != 3) y.fail("origin", "must be [x, y, yaw]");
    if (std::abs(o[2]) > 1e-9) y.fail("origin", "yaw must be 0 (rotated maps are not supported)");
    m.ox = o[0];
    m.oy = o[1];
    m.negate = y.integer("negate", 0, 0, 1) != 0;
    m.occ = y.number("occupied_thresh", 0.65, 0.0, 1.0);
    m.fre = y.number("free_thresh", 0.196, 0.0, 1.0);
    if (m.fre > m.occ) y.fail("free_thresh", "must be <= occupied_thresh");
    const std::string mode = y.oneOf("mode", "trinary", {"trinary"});
    (void)mode;
    return m;
  });
  if (!meta.ok()) return meta.error();
  std::filesystem::path img = meta->image;
  if (img.is_relative()) img = std::filesystem::path(yaml_path).parent_path() / img;
  cv::Mat m = cv::imread(img.string(), cv::IMREAD_GRAYSCALE);
  if (m.empty()) return fileError(ErrorCode::kIo, yaml_path, 1, "cannot read image '" + img.string() + "'");
  OccupancyGrid g;
  g.geometry.width = m.cols;
  g.geometry.height = m.rows;
  g.geometry.resolution = meta->res;
  g.geometry.origin = Vec2(meta->ox, meta->oy);
  g.cells.resize(g.geometry.cells());
  for (int r = 0; r < m.rows; ++r) {
    const auto* row = m.ptr<std::uint8_t>(m.rows - 1 - r);
    for (int c = 0; c < m.cols; ++c) {
      const double p = meta->negate ? row[c] / 255.0 : (255.0 - row[c]) / 255.0;
      g.cells[g.geometry.index(c, r)] =
          p > meta->occ ? OccupancyGrid::kOccupied : p < meta->fre ? OccupancyGrid::kFree : OccupancyGrid::kUnknown;
    }
  }
  return g;
}

Status writeRosMap(const OccupancyGrid& grid, const std::string& yaml_path) {
  const GridGeometry& g = grid.geometry;
  if (g.width <= 0 || g.height <= 0 || grid.cells.size() != g.cells())
    return makeError(ErrorCode::kInvalidArgument, "cannot write an empty or inconsistent grid to " + yaml_path);
  std::filesystem::path pgm = std::filesystem::path(yaml_path).replace_extension(".pgm");
  cv::Mat m(g.height, g.width, CV_8UC1);
  for (int r = 0; r < g.height; ++r) {
    auto* row = m.ptr<std::uint8_t>(g.height - 1 - r);
    for (int c = 0; c < g.width; ++c) {
      const std::uint8_t v = grid.cells[g.index(c, r)];
      row[c] = v == OccupancyGrid::kFree ? 254 : v == OccupancyGrid::kUnknown ? 205 : 0;
    }
  }
  if (!cv::imwrite(pgm.string(), m)) return makeError(ErrorCode::kIo, "cannot write " + pgm.string());
  std::ofstream y(yaml_path);
  y.precision(12);
  y << "image: " << pgm.filename().string() << "\nresolution: " << g.resolution << "\norigin: [" << g.origin.x()
    << ", " << g.origin.y() << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (!y) return makeError(ErrorCode::kIo, "cannot write " + yaml_path);
  return okStatus();
}

Result<OccupancyGrid> readMovingAiMap(const std::string& path, double cell_m) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m))
    return makeError(ErrorCode::kInvalidArgument, "Moving AI map " + path + " needs a cell size > 0 (--cell <m>)");
  std::ifstream in(path);
  if (!in) return makeError(ErrorCode::kIo, "cannot open " + path);
  std::string line, word;
  int w = -1, h = -1, ln = 0;
  for (;;) {
    if (!std::getline(in, line)) return fileError(ErrorCode::kParse, path, ln, "unexpected end of file before 'map'");
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    ls >> word;
    if (word == "type") continue;
    if (word == "height" || word == "width") {
      int v = -1;
      if (!(ls >> v) || v <= 0 || v > 100000) return fileError(ErrorCode::kParse, path, ln, "bad " + word + " '" + line + "'");
      (word == "height" ? h : w) = v;
      continue;
    }
    if (word == "map") break;
    return fileError(ErrorCode::kParse, path, ln, "unexpected header line '" + line + "'");
  }
  if (w <= 0 || h <= 0) return fileError(ErrorCode::kParse, path, ln, "missing width or height before 'map'");
  OccupancyGrid g;
  g.geometry.width = w;
  g.geometry.height = h;
  g.geometry.resolution = cell_m;
  g.cells.assign(g.geometry.cells(), OccupancyGrid::kOccupied);
  for (int fr = 0; fr < h; ++fr) {
    if (!std::getline(in, line)) return fileError(ErrorCode::kParse, path, ln + 1, "expected " + std::to_string(h) + " map rows, got " + std::to_string(fr));
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (static_cast<int>(line.size()) != w)
      return fileError(ErrorCode::kParse, path, ln, "row has " + std::to_string(line.size()) + " characters, expected " + std::to_string(w));
    for (int c = 0; c < w; ++c) {
      const char ch = line[static_cast<std::size_t>(c)];
      if (ch == '.' || ch == 'G' || ch == 'S') g.cells[g.geometry.index(c, h - 1 - fr)] = OccupancyGrid::kFree;
      else if (ch != '@' && ch != 'O' && ch != 'T' && ch != 'W')
        return fileError(ErrorCode::kParse, path, ln, std::string("column ") + std::to_string(c + 1) + ": unknown terrain '" + ch + "'");
    }
  }
  return g;
}

Result<std::vector<MovingAiProblem>> readMovingAiScen(const std::string& path) {
  std::ifstream in(path);
  if (!in) return makeError(ErrorCode::kIo, "cannot open " + path);
  std::vector<MovingAiProblem> out;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.rfind("version", 0) == 0) continue;
    std::istringstream ls(line);
    MovingAiProblem p;
    std::string map;
    int mw = 0, mh = 0;
    if (!(ls >> p.bucket >> map >> mw >> mh >> p.start_col >> p.start_row >> p.goal_col >> p.goal_row >> p.optimal_length))
      return fileError(ErrorCode::kParse, path, ln, "expected 9 tab-separated columns");
    out.push_back(p);
  }
  return out;
}

Vec2 movingAiCellCentre(const OccupancyGrid& grid, int col, int row_from_top) {
  return grid.geometry.cellCentre(col, grid.geometry.height - 1 - row_from_top);
}

Result<TpcapCase> readTpcapCase(const std::string& path, double res, double margin) {
  std::ifstream in(path);
  if (!in) return makeError(ErrorCode::kIo, "cannot open " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  std::vector<double> v;
  {
    std::size_t pos = 0;
    int field = 0;
    while (pos < text.size()) {
      std::size_t end = text.find_first_of(",\r\n", pos);
      if (end == std::string::npos) end = text.size();
      std::string tok = text.substr(pos, end - pos);
      pos = end + 1;
      tok.erase(0, tok.find_first_not_of(" \t"));
      tok.erase(tok.find_last_not_of(" \t") + 1);
      if (tok.empty()) continue;
      ++field;
      char* e = nullptr;
      const double d = std::strtod(tok.c_str(), &e);
      if (e == tok.c_str() || *e != '\0' || !std::isfinite(d))
        return fileError(ErrorCode::kParse, path, 1, "field " + std::to_string(field) + ": not a number '" + tok + "'");
      v.push_back(d);
    }
  }
  if (v.size() < 7) return fileError(ErrorCode::kParse, path, 1, "expected start(3), goal(3), obstacle count; got " + std::to_string(v.size()) + " fields");
  const double nobs = v[6];
  if (nobs < 0 || nobs != std::floor(nobs) || nobs > 10000) return fileError(ErrorCode::kParse, path, 1, "field 7: bad obstacle count");
  const std::size_t n = static_cast<std::size_t>(nobs);
  if (v.size() < 7 + n) return fileError(ErrorCode::kParse, path, 1, "missing vertex counts");
  std::size_t need = 7 + n;
  for (std::size_t i = 0; i < n; ++i) {
    const double k = v[7 + i];
    if (k < 3 || k != std::floor(k) || k > 10000) return fileError(ErrorCode::kParse, path, 1, "field " + std::to_string(8 + i) + ": bad vertex count");
    need += 2 * static_cast<std::size_t>(k);
  }
  if (v.size() != need)
    return fileError(ErrorCode::kParse, path, 1, "expected " + std::to_string(need) + " fields, got " + std::to_string(v.size()));
  TpcapCase tc;
  tc.offset = Vec2(v[0], v[1]);  // re-centre on the start: huge coordinates stay exact enough
  tc.start = {v[0] - tc.offset.x(), v[1] - tc.offset.y(), wrapAngle(v[2])};
  tc.goal = {v[3] - tc.offset.x(), v[4] - tc.offset.y(), wrapAngle(v[5])};
  std::size_t p = 7 + n;
  Vec2 lo(std::min(tc.start.x, tc.goal.x), std::min(tc.start.y, tc.goal.y)), hi(std::max(tc.start.x, tc.goal.x), std::max(tc.start.y, tc.goal.y));
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(v[7 + i]);
    std::vector<Vec2> poly;
    for (std::size_t j = 0; j < k; ++j, p += 2) {
      poly.emplace_back(v[p] - tc.offset.x(), v[p + 1] - tc.offset.y());
      lo = lo.cwiseMin(poly.back());
      hi = hi.cwiseMax(poly.back());
    }
    tc.obstacles.push_back(std::move(poly));
  }
  if ((hi - lo).maxCoeff() > 2000.0) return fileError(ErrorCode::kParse, path, 1, "case spans more than 2 km after re-centring");
  GridGeometry& g = tc.grid.geometry;
  g.resolution = res;
  g.origin = lo - Vec2(margin, margin);
  g.width = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin) / res));
  g.height = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin) / res));
  cv::Mat m = cv::Mat::zeros(g.height, g.width, CV_8UC1);
  for (const auto& poly : tc.obstacles) {
    std::vector<cv::Point> pts;
    for (const Vec2& q : poly)
      pts.emplace_back(static_cast<int>(std::lround((q.x() - g.origin.x()) / res - 0.5)),
                       static_cast<int>(std::lround((q.y() - g.origin.y()) / res - 0.5)));
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255));
    cv::polylines(m, std::vector<std::vector<cv::Point>>{pts}, true, cv::Scalar(255));
  }
  tc.grid.cells.resize(g.cells());
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c)
      tc.grid.cells[g.index(c, r)] = m.at<std::uint8_t>(r, c) ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
  return tc;
}

Result<OccupancyGrid> readAnyMap(const std::string& path, double cell_m) {
  if (endsWith(path, ".yaml") || endsWith(path, ".yml")) return readRosMap(path);
  if (endsWith(path, ".map")) return readMovingAiMap(path, cell_m);
  return makeError(ErrorCode::kInvalidArgument, "unknown map format '" + path + "' (expected .yaml (ROS map_server) or .map (Moving AI))");
}

}  // namespace bisnav
