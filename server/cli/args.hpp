#pragma once
// Tiny argument parser shared by the CLI commands: `--key value`, `--flag`, positionals.
// Errors are thrown as UsageError (caught by each command, exit 2 with the one-line message).
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace bisnav::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  // flags: options that take no value. Every other --option takes exactly one value, except those in
  // multi (which take every following non-option word).
  Args(int argc, char** argv, std::set<std::string> flags, std::set<std::string> multi = {});

  bool flag(const std::string& name) const { return flags_set_.count(name) > 0; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string str(const std::string& name) const;                         // required
  std::string str(const std::string& name, const std::string& def) const;  // optional
  double num(const std::string& name) const;
  double num(const std::string& name, double def) const;
  long integer(const std::string& name, long def) const;
  std::vector<double> numList(const std::string& name, std::size_t n) const;  // "a,b,c" with n values
  std::vector<std::string> multi(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  // Throws if an option was given that is not in `known`.
  void allowOnly(const std::set<std::string>& known) const;

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> multi_;
  std::set<std::string> flags_set_;
  std::vector<std::string> positional_;
};

double parseNumber(const std::string& text, const std::string& what);

}  // namespace bisnav::cli
