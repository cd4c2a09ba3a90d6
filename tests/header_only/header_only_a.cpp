// The header-only consumer, part 1: the core types, stroke operations, meshes,
// closest points, mesh measures and the deformation energy terms, with no
// library linked. Prints one line per check and exits non-zero on a failure.
#include <cmath>
#include <cstdio>

#include "header_only_parts.h"

using namespace autosculpt;

namespace {
int failures = 0;
void check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
  failures += !ok;
}
}  // namespace

int main() {
  check(to_string(BrushType::SnakeHook) == "snake_hook" && parse_brush_type("clay") == BrushType::Clay,
        "brush names round-trip");
  Stroke s;
  s.radius = 0.1;
  for (int i = 0; i < 5; ++i) {
    Sample x;
    x.p = Vec3(0.1 * i, 0, 0);
    x.radius = 0.1;
    s.samples.push_back(x);
  }
  check(std::abs(s.arc_length() - 0.4) < 1e-12, "arc length");
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  m.linear() *= 2.0;
  check(std::abs(transformed_stroke(s, m).radius - 0.2) < 1e-12, "transform_stroke scales radii by cbrt|det|");
  check(lerp_sample(s.samples[0], s.samples[1], 0.5).p.isApprox(Vec3(0.05, 0, 0)), "lerp_sample");

  Session session;
  Keyframe f;
  f.index = 0;
  f.operations.emplace_back(s);
  session.frames.push_back(f);
  session.reindex();
  session.resolve_meshes();
  check(session.frames[0].current_mesh && session.frames[0].current_mesh->check().empty(),
        "a session resolves its default base mesh");

  const TriangleMesh sphere = make_icosphere(3, 2.0);
  check(std::abs(enclosed_volume(sphere) - 4.0 / 3.0 * M_PI * 8.0) < 0.1 * 33.5, "icosphere volume");
  const TopologyReport t = topology_report(sphere);
  check(t.boundary_edges == 0 && t.nonmanifold_edges == 0 && t.vertices - t.edges + t.faces == 2,
        "icosphere is a closed genus-0 surface");
  SurfaceQuery q(sphere);
  const SurfacePoint c = q.closest(Vec3(0, 0, 5));
  check(std::abs(c.point.norm() - 2.0) < 0.05, "closest point on the sphere");

  const std::vector<double> w = skinning_weights({0.0, 1.0, 2.0}, 2);
  check(w.size() == 2 && std::abs(w[0] - 2.0 / 3.0) < 1e-12, "skinning weights (Eq. 4)");
  const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double r[6];
  RigidTerm{1.0}(I, r);
  check(r[0] == 0 && r[3] == 0, "E_rigid is 0 at the identity");

  failures += check_similarity_and_matching();
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
