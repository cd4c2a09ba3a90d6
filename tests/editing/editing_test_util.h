#pragma once
// Helpers shared by the editing tests: scratch folders and small sessions.
#include <cstdlib>
#include <string>
#include <sys/stat.h>

#include "autosculpt/core/session.h"
#include "autosculpt/core/stroke.h"

namespace editing_test {

/// A fresh folder under $AUTOSCULPT_TMP (or /tmp) named `name`.
inline std::string scratch_dir(const std::string& name) {
  const char* base = std::getenv("AUTOSCULPT_TMP");
  std::string root = base && *base ? base : "/tmp/autosculpt-viewer-tests";
  std::string cmd = "mkdir -p '" + root + "' && rm -rf '" + root + "/" + name + "' && mkdir -p '" + root + "/" + name + "'";
  if (std::system(cmd.c_str()) != 0) return root;
  return root + "/" + name;
}

/// A clay stroke across the unit sphere's +X side (the default base shape).
inline autosculpt::Stroke sphere_stroke(double z, double pressure = 0.8) {
  autosculpt::Stroke s;
  s.brush = autosculpt::BrushType::Clay;
  s.radius = 0.15;
  s.strength = 0.5;
  for (int i = 0; i < 8; ++i) {
    const double a = -0.4 + 0.1 * i;
    autosculpt::Vec3 p(std::cos(a), std::sin(a), z);
    p.normalize();
    autosculpt::Sample x;
    x.p = p;
    x.n = p;
    x.radius = s.radius;
    x.pressure = pressure;
    s.samples.push_back(x);
  }
  return s;
}

}  // namespace editing_test
