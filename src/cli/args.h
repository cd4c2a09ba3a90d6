#pragma once
// A small argument parser for the autosculpt subcommands: options "--name VALUE"
// or "--name=VALUE", flags, positionals, and --help. Errors are UsageError.
#include <stdexcept>
#include <string>
#include <vector>

namespace cli {

class UsageError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class Args {
public:
  Args(std::vector<std::string> argv, std::string command, std::string usage);

  /// True (after printing the usage to stdout) when --help or -h was given.
  bool help() const;
  /// The value of option `name` ("" when absent); throws when required and absent.
  std::string value(const std::string& name, bool required = false);
  /// All values of a repeatable option.
  std::vector<std::string> values(const std::string& name);
  /// Whether flag `name` was given.
  bool flag(const std::string& name);
  /// Requires exactly n positionals.
  void expect_positionals(std::size_t n, const std::string& names);
  const std::string& positional(std::size_t i) const { return positionals_.at(i); }
  std::size_t positional_count() const { return positionals_.size(); }
  /// Throws for any argument that was not consumed (unknown option, extra positional).
  void finish();

private:
  std::vector<std::string> argv_;
  std::vector<bool> used_;
  std::vector<std::string> positionals_;
  std::string command_, usage_;
  bool help_ = false;
  bool positionals_taken_ = false;
  void take_positionals();
};

/// Parses a whole-string base-10 integer in int range; throws UsageError naming `what`.
int parse_int(const std::string& s, const std::string& what);
/// Parses a finite double; throws UsageError naming `what`.
double parse_double(const std::string& s, const std::string& what);
/// The value of --fps: `fallback` when `s` is empty, else a finite number > 0.
double parse_fps(const std::string& s, double fallback = 24.0);

/// Writes `text` to standard output when `path` is empty, else atomically to
/// `path` (never a partial file).
void write_output(const std::string& text, const std::string& path);

}  // namespace cli
