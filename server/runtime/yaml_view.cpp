#include "server/runtime/yaml_view.hpp"

#include <cmath>
#include <sstream>

namespace bisnav {
namespace {

std::string formatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

YamlView::YamlView(YAML::Node node, std::shared_ptr<const std::string> file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

YamlView YamlView::loadFile(const std::string& file) {
  YAML::Node n;
  try {
    n = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(file + ": cannot open file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!n.IsMap()) throw ConfigError(file + ": the top level must be a mapping");
  return YamlView(n, std::make_shared<const std::string>(file), "");
}

YamlView YamlView::loadString(const std::string& text, const std::string& name) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!n.IsMap()) throw ConfigError(name + ": the top level must be a mapping");
  return YamlView(n, std::make_shared<const std::string>(name), "");
}

std::string YamlView::where() const {
  const auto m = node_.Mark();
  if (m.line < 0) return *file_;
  return *file_ + ":" + std::to_string(m.line + 1);
}

std::string YamlView::keyPath(std::string_view key) const {
  if (path_.empty()) return std::string(key);
  if (key.empty()) return path_;
  return path_ + "." + std::string(key);
}

void YamlView::fail(std::string_view key, const std::string& message) const {
  std::string loc = where();
  if (!key.empty() && node_.IsMap() && node_[std::string(key)]) {
    const auto m = node_[std::string(key)].Mark();
    if (m.line >= 0) loc = *file_ + ":" + std::to_string(m.line + 1);
  }
  throw ConfigError(loc + ": " + keyPath(key) + ": " + message);
}

bool YamlView::has(std::string_view key) const {
  return node_.IsMap() && node_[std::string(key)] && !node_[std::string(key)].IsNull();
}

YamlView YamlView::child(std::string_view key) const {
  if (!has(key)) fail(key, "required key is missing");
  return YamlView(node_[std::string(key)], file_, keyPath(key));
}

std::optional<YamlView> YamlView::optional(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::vector<YamlView> YamlView::items() const {
  if (!node_.IsSequence()) fail("", "must be a list");
  std::vector<YamlView> out;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.emplace_back(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
  }
  return out;
}

std::vector<YamlView> YamlView::list(std::string_view key) const { return child(key).items(); }

double YamlView::asNumber() const {
  if (!node_.IsScalar()) fail("", "must be a number");
  double v = 0.0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("", "'" + node_.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v)) fail("", "must be finite");
  return v;
}

double YamlView::number(std::string_view key, double lo, double hi, bool hi_open) const {
  const double v = child(key).asNumber();
  const bool ok = v >= lo && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    fail(key, "= " + formatNumber(v) + " is out of range [" + formatNumber(lo) + ", " + formatNumber(hi) +
                  (hi_open ? ")" : "]"));
  }
  return v;
}

double YamlView::number(std::string_view key, double def, double lo, double hi, bool hi_open) const {
  if (!has(key)) return def;
  return number(key, lo, hi, hi_open);
}

int YamlView::integer(std::string_view key, int def, int lo, int hi) const {
  if (!has(key)) return def;
  const double v = number(key, lo, hi);
  if (v != std::floor(v)) fail(key, "= " + formatNumber(v) + " must be an integer");
  return static_cast<int>(v);
}

bool YamlView::boolean(std::string_view key, bool def) const {
  if (!has(key)) return def;
  const auto n = node_[std::string(key)];
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "'" + n.Scalar() + "' must be true or false");
  }
}

std::string YamlView::string(std::string_view key) const {
  const auto c = child(key);
  if (!c.node_.IsScalar()) fail(key, "must be a string");
  return c.node_.Scalar();
}

std::string YamlView::string(std::string_view key, const std::string& def) const {
  if (!has(key)) return def;
  return string(key);
}

std::string YamlView::oneOf(std::string_view key, const std::string& def,
                            std::initializer_list<std::string_view> allowed) const {
  const std::string v = string(key, def);
  for (auto a : allowed) {
    if (v == a) return v;
  }
  std::string list;
  for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  fail(key, "'" + v + "' is not one of {" + list + "}");
}

std::vector<double> YamlView::numbers(std::string_view key) const {
  std::vector<double> out;
  for (const auto& item : list(key)) out.push_back(item.asNumber());
  return out;
}

void YamlView::rejectUnknown(std::initializer_list<std::string_view> allowed) const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    bool known = false;
    for (auto a : allowed) known = known || (k == a);
    if (!known) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      const auto m = kv.first.Mark();
      throw ConfigError(*file_ + ":" + std::to_string(m.line + 1) + ": " + keyPath(k) +
                        ": unknown key (allowed: " + list + ")");
    }
  }
}

}  // namespace bisnav
