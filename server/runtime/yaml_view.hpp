#pragma once
// Typed, validated reading of YAML configuration (yaml-cpp). Every error names the file, the line,
// the full key path and the allowed range, e.g.
//   config/vehicle/cycab.yaml:7: vehicle.coupling.k = 1.5 is out of range [-1, 1)
// Parsing happens once at start-up: errors are thrown as ConfigError and turned into a Result at
// the top (toResult). Unknown keys are rejected (rejectUnknown) so that typos do not pass silently.
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "navigation/core/result.hpp"

namespace bisnav {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class YamlView {
 public:
  YamlView(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);
  static YamlView loadFile(const std::string& file);              // throws ConfigError
  static YamlView loadString(const std::string& text, const std::string& name);

  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return *file_; }
  const std::string& path() const { return path_; }
  std::string where() const;  // "file:line"
  std::string keyPath(std::string_view key) const;

  bool has(std::string_view key) const;
  YamlView child(std::string_view key) const;  // required map or value
  std::optional<YamlView> optional(std::string_view key) const;
  std::vector<YamlView> list(std::string_view key) const;  // required sequence
  std::vector<YamlView> items() const;                      // this node as a sequence

  // Numbers: [lo, hi] inclusive unless hi_open; the error names the range.
  double number(std::string_view key, double lo, double hi, bool hi_open = false) const;
  double number(std::string_view key, double def, double lo, double hi, bool hi_open = false) const;
  int integer(std::string_view key, int def, int lo, int hi) const;
  bool boolean(std::string_view key, bool def) const;
  std::string string(std::string_view key) const;
  std::string string(std::string_view key, const std::string& def) const;
  std::string oneOf(std::string_view key, const std::string& def, std::initializer_list<std::string_view> allowed) const;
  std::vector<double> numbers(std::string_view key) const;  // sequence of numbers
  double asNumber() const;                                  // this scalar

  void rejectUnknown(std::initializer_list<std::string_view> allowed) const;
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

 private:
  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
};

// Runs f (which may throw ConfigError / YAML::Exception) and returns its value or a kInvalidArgument error.
template <typename F>
auto toResult(F&& f) -> Result<decltype(f())> {
  try {
    return f();
  } catch (const ConfigError& e) {
    return makeError(ErrorCode::kInvalidArgument, e.what());
  } catch (const YAML::Exception& e) {
    return makeError(ErrorCode::kParse, e.what());
  }
}

}  // namespace bisnav
