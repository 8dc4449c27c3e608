#include "server/cli/args.hpp"

#include <cmath>
#include <sstream>

namespace bisnav::cli {

double parseNumber(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    throw UsageError(what + ": '" + text + "' is not a number");
  }
  if (used != text.size()) throw UsageError(what + ": '" + text + "' is not a number");
  if (!std::isfinite(v)) throw UsageError(what + ": '" + text + "' must be finite");
  return v;
}

Args::Args(int argc, char** argv, std::set<std::string> flags, std::set<std::string> multi) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a.substr(2);
      const auto eq = name.find('=');
      if (eq != std::string::npos) {
        values_[name.substr(0, eq)] = name.substr(eq + 1);
        continue;
      }
      if (flags.count(name)) {
        flags_set_.insert(name);
      } else if (multi.count(name)) {
        auto& list = multi_[name];
        while (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) list.emplace_back(argv[++i]);
        if (list.empty()) throw UsageError("--" + name + " needs at least one value");
        values_[name] = list.front();
      } else {
        if (i + 1 >= argc) throw UsageError("--" + name + " needs a value");
        values_[name] = argv[++i];
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::string Args::str(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw UsageError("missing --" + name);
  return it->second;
}

std::string Args::str(const std::string& name, const std::string& def) const {
  auto it = values_.find(name);
  return it == values_.end() ? def : it->second;
}

double Args::num(const std::string& name) const { return parseNumber(str(name), "--" + name); }

double Args::num(const std::string& name, double def) const { return has(name) ? num(name) : def; }

long Args::integer(const std::string& name, long def) const {
  if (!has(name)) return def;
  const double v = num(name);
  if (v != std::floor(v)) throw UsageError("--" + name + ": must be an integer");
  return static_cast<long>(v);
}

std::vector<double> Args::numList(const std::string& name, std::size_t n) const {
  const std::string text = str(name);
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parseNumber(item, "--" + name));
  if (n != 0 && out.size() != n) {
    throw UsageError("--" + name + ": expected " + std::to_string(n) + " comma-separated numbers, got '" + text + "'");
  }
  return out;
}

std::vector<std::string> Args::multi(const std::string& name) const {
  auto it = multi_.find(name);
  return it == multi_.end() ? std::vector<std::string>{} : it->second;
}

void Args::allowOnly(const std::set<std::string>& known) const {
  for (const auto& [k, v] : values_) {
    if (!known.count(k)) throw UsageError("unknown option --" + k);
  }
  for (const auto& k : flags_set_) {
    if (!known.count(k)) throw UsageError("unknown option --" + k);
  }
}

}  // namespace bisnav::cli
