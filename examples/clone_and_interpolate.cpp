// Two autocomplete tools on a document: the workflow clone (copy the strokes
// under one gesture to another place) and the workflow interpolation (the
// in-betweens of two keyframes, made by replaying partial operations).
#include <cmath>
#include <cstdio>
#include <vector>

#include "autosculpt/autocomplete/interpolation.h"
#include "autosculpt/autocomplete/workflow_clone.h"
#include "autosculpt/core/error.h"
#include "autosculpt/sculpt/sculpt_document.h"

using namespace autosculpt;

namespace {

Vec3 on_sphere(double lat, double lon) {
  return {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
}

// A stroke of brush `b` through `points`, normals pointing outwards.
Stroke make_stroke(BrushType b, double radius, const std::vector<Vec3>& points) {
  Stroke s;
  s.brush = b;
  s.mode = default_mode(b);
  s.radius = radius;
  for (const Vec3& p : points) {
    Sample x;
    x.p = p;
    x.n = p.normalized();
    x.radius = radius;
    s.samples.push_back(x);
  }
  return s;
}

// A gesture along the meridian `lon`, from latitude -0.6 to 0.6, in frame `frame`.
CloneGesture meridian(int frame, double lon) {
  CloneGesture g;
  g.frame = frame;
  for (int i = 0; i <= 12; ++i) g.points.push_back(on_sphere(-0.6 + 0.1 * i, lon));
  return g;
}

}  // namespace

int main() {
  try {
    SculptDocument doc;
    doc.add_frame_from_base(0);
    // Three ribs across the meridian at longitude 0.
    for (double lat : {-0.4, 0.0, 0.4})
      doc.apply(make_stroke(BrushType::Draw, 0.07, {on_sphere(lat, -0.15), on_sphere(lat, 0.0), on_sphere(lat, 0.15)}));

    // Clone: the strokes under the source gesture, onto the meridian at longitude 2.
    const Suggestion clone = clone_workflow(doc.session(), meridian(0, 0.0), meridian(0, 2.0));
    std::printf("clone suggests %zu strokes\n", clone.strokes.size());
    const std::vector<StrokeId> ids = accept(doc, clone);  // applied with the real brushes
    int cloned = 0;
    for (const Stroke* s : doc.session().frames[0].strokes()) cloned += s->origin == StrokeOrigin::Clone;
    std::printf("accepted: %zu strokes added, %d recorded with origin clone\n", ids.size(), cloned);

    // Keyframe 8: a copy of keyframe 0, turned about z, with a horn pulled out of the top.
    doc.add_frame_copy(8, 0);
    Manipulation turn;
    turn.op = ManipulationOp::Rotate;
    turn.axis = Vec3::UnitZ();
    turn.angle = 0.6;
    doc.apply(turn);
    doc.apply(make_stroke(BrushType::Drag, 0.2, {{0, 0, 1}, {0, 0, 1.25}, {0, 0, 1.5}}));

    // Three in-betweens at t = 1/4, 1/2, 3/4: keyframe 0 with keyframe 8's
    // operations performed up to t (the turn by t * 0.6, the horn t of its length).
    const std::vector<InBetween> in = interpolate(doc.session(), 0, 1, 3);
    bool growing = true;
    double last = 1.0;
    for (const InBetween& b : in) {
      double top = -INFINITY;
      for (const Vec3& p : b.mesh.positions) top = std::max(top, p.z());
      std::printf("t = %.2f: %zu operations replayed, %zu vertices, top at z = %.3f\n", b.t, b.operations.size(),
                  b.mesh.vertex_count(), top);
      growing = growing && top > last;
      last = top;
    }
    const double end = doc.mesh().bounds().max().z();
    std::printf("%zu in-betweens, the horn grows monotonically towards keyframe 8 (z = %.3f): %s\n", in.size(), end,
                growing && last < end ? "yes" : "no");
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
