// A host sculpting tool's loop with BrushPredictor: the host has its own mesh
// and strokes (no session file). Keyframe 0 holds four strokes on an egg; in
// keyframe 1 the egg has turned, moved and grown, and the user brushes the
// strokes again, one by one and not quite where they were. After each stroke
// the predictor proposes the ones still missing; we measure how far each hint
// is from where the user will brush that stroke.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <utility>
#include <vector>

#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/predict/brush_predictor.h"

using namespace autosculpt;

constexpr double kRadius = 0.08;

// A clay stroke of `n` samples along a latitude of the host's surface (its closest points).
static Stroke latitude_stroke(StrokeId id, const SurfaceQuery& surface, double lat, double lon0, double lon1, int n) {
  Stroke s;
  s.id = id;
  s.brush = BrushType::Clay;
  s.mode = default_mode(s.brush);
  s.radius = kRadius;
  for (int i = 0; i < n; ++i) {
    const double lon = lon0 + (lon1 - lon0) * i / (n - 1);
    const SurfacePoint sp = surface.closest(Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)));
    Sample x;
    x.p = sp.point, x.n = sp.normal, x.brush = s.brush, x.radius = kRadius, x.pressure = 0.8, x.index = i;
    s.samples.push_back(x);
  }
  return s;
}

int main() {
  // The host's shape in keyframe 0: an icosphere stretched into an egg.
  TriangleMesh egg = make_icosphere(4);
  for (Vec3& p : egg.positions) p = p.cwiseProduct(Vec3(1.3, 1.0, 0.8));
  egg.compute_vertex_normals();
  const SurfaceQuery surface0(egg);

  Keyframe f0;
  f0.index = 0;
  f0.start_mesh = f0.current_mesh = std::make_shared<const TriangleMesh>(egg);
  f0.operations.emplace_back(latitude_stroke(1, surface0, 0.5, 0.0, 0.9, 8));
  f0.operations.emplace_back(latitude_stroke(2, surface0, 0.1, 0.3, 0.9, 6));
  f0.operations.emplace_back(latitude_stroke(3, surface0, -0.3, -0.2, 1.2, 10));
  f0.operations.emplace_back(latitude_stroke(4, surface0, -0.7, 0.4, 1.0, 5));

  // Keyframe 1 (the host's animation): the egg turned 25 degrees about z, moved, 15% longer.
  const Eigen::Affine3d motion = Eigen::Translation3d(0.2, 0.0, 0.1) * Eigen::AngleAxisd(0.436, Vec3::UnitZ()) *
                                 Eigen::Scaling(1.15, 1.0, 1.0);
  TriangleMesh moved = egg;
  for (Vec3& p : moved.positions) p = motion * p;
  moved.compute_vertex_normals();
  Keyframe f1;
  f1.index = 1;
  f1.start_mesh = f1.current_mesh = std::make_shared<const TriangleMesh>(moved);

  BrushPredictor predictor;  // the paper's method with its parameters
  predictor.set_source(f0);  // once per frame
  const std::vector<const Stroke*> truth = std::as_const(f0).strokes();
  int hinted = 0, close = 0;
  for (const Stroke* stroke : truth) {
    // The user brushes the next stroke in keyframe 1, a hand's wobble off (a fifth of a radius).
    Stroke brushed = *stroke;
    brushed.id += 10;
    for (Sample& x : brushed.samples) {
      x.p = motion * x.p + 0.2 * kRadius * Vec3(std::sin(0.7 * x.index), std::cos(0.5 * x.index), 0.0);
      x.n = (motion.linear().inverse().transpose() * x.n).normalized();
    }
    f1.operations.emplace_back(brushed);

    const Hints hints = predictor.predict(f1);  // continues from the previous update
    std::printf("after stroke %lld: %zu hints, %.1f ms\n", static_cast<long long>(brushed.id), hints.hints.size(),
                predictor.timings().total);
    for (const StrokeHint& h : hints.hints) {
      // Mean distance, in brush radii, from the hint to the moved source stroke.
      const Stroke& src = **std::find_if(truth.begin(), truth.end(), [&](const Stroke* s) { return s->id == h.source; });
      double d = 0;
      for (const Sample& x : h.samples) {
        double best = INFINITY;
        for (const Sample& t : src.samples) best = std::min(best, (x.p - motion * t.p).norm());
        d += best / kRadius / static_cast<double>(h.samples.size());
      }
      std::printf("  hint from source stroke %lld: %zu samples, %.2f radii from the truth\n",
                  static_cast<long long>(h.source), h.samples.size(), d);
      ++hinted;
      close += d < 1.0;
    }
  }
  std::printf("%d of %d hints within one brush radius of the truth\n", close, hinted);
  return 0;
}
