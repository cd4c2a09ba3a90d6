#include "cli/args.h"

#include "autosculpt/io/atomic_file.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cctype>
#include <cstdlib>

namespace cli {

Args::Args(std::vector<std::string> argv, std::string command, std::string usage)
    : argv_(std::move(argv)), used_(argv_.size(), false), command_(std::move(command)),
      usage_(std::move(usage)) {
  for (const std::string& a : argv_)
    if (a == "--help" || a == "-h") help_ = true;
  if (help_) std::fputs(usage_.c_str(), stdout);
}

bool Args::help() const { return help_; }

std::string Args::value(const std::string& name, bool required) {
  std::string out;
  bool found = false;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (used_[i]) continue;
    const std::string& a = argv_[i];
    if (a == name) {
      if (i + 1 >= argv_.size()) throw UsageError(command_ + ": " + name + " needs a value");
      if (found) throw UsageError(command_ + ": " + name + " given twice");
      used_[i] = used_[i + 1] = true;
      out = argv_[i + 1];
      found = true;
      ++i;
    } else if (a.rfind(name + "=", 0) == 0) {
      if (found) throw UsageError(command_ + ": " + name + " given twice");
      used_[i] = true;
      out = a.substr(name.size() + 1);
      found = true;
    }
  }
  if (required && !found) throw UsageError(command_ + ": " + name + " is required (see --help)");
  if (found && out.empty()) throw UsageError(command_ + ": " + name + " needs a non-empty value");
  return out;
}

std::vector<std::string> Args::values(const std::string& name) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (used_[i]) continue;
    if (argv_[i] == name) {
      if (i + 1 >= argv_.size()) throw UsageError(command_ + ": " + name + " needs a value");
      used_[i] = used_[i + 1] = true;
      out.push_back(argv_[i + 1]);
      ++i;
    } else if (argv_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      out.push_back(argv_[i].substr(name.size() + 1));
    }
  }
  return out;
}

bool Args::flag(const std::string& name) {
  bool found = false;
  for (std::size_t i = 0; i < argv_.size(); ++i)
    if (!used_[i] && argv_[i] == name) used_[i] = found = true;
  return found;
}

void Args::take_positionals() {
  if (positionals_taken_) return;
  positionals_taken_ = true;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (used_[i]) continue;
    const std::string& a = argv_[i];
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.')))
      continue;  // an unknown option: finish() reports it
    used_[i] = true;
    positionals_.push_back(a);
  }
}

void Args::expect_positionals(std::size_t n, const std::string& names) {
  take_positionals();
  if (positionals_.size() < n) throw UsageError(command_ + ": missing " + names + " (see --help)");
  if (positionals_.size() > n)
    throw UsageError(command_ + ": unexpected argument '" + positionals_[n] + "' (see --help)");
}

void Args::finish() {
  take_positionals();
  for (std::size_t i = 0; i < argv_.size(); ++i)
    if (!used_[i]) throw UsageError(command_ + ": unknown option '" + argv_[i] + "' (see --help)");
}

int parse_int(const std::string& s, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || v < INT_MIN || v > INT_MAX)
    throw UsageError(what + ": '" + s + "' is not an integer");
  return static_cast<int>(v);
}

double parse_double(const std::string& s, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v))
    throw UsageError(what + ": '" + s + "' is not a finite number");
  return v;
}

double parse_fps(const std::string& s, double fallback) {
  if (s.empty()) return fallback;
  const double fps = parse_double(s, "--fps");
  if (!(fps > 0)) throw UsageError("--fps: must be > 0");
  return fps;
}

void write_output(const std::string& text, const std::string& path) {
  if (path.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
  } else {
    autosculpt::write_file_atomically(path, text);
  }
}

}  // namespace cli
