// Sculpting with SculptDocument: brush a few strokes on the default sphere,
// undo one, turn the shape in a second keyframe, and export the animation as
// binary glTF (and the session it was sculpted in).
//
//   example_sculpt_and_export OUT_DIR
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/mesh_io.h"
#include "autosculpt/sculpt/animation_export.h"
#include "autosculpt/sculpt/sculpt_document.h"

using namespace autosculpt;

namespace {

// A stroke of brush `b` through `points` (on or off the unit sphere), normals pointing outwards.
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

// `n` points along the unit sphere's latitude `lat` from longitude lon0 to lon1.
std::vector<Vec3> latitude(double lat, double lon0, double lon1, int n) {
  std::vector<Vec3> v;
  for (int i = 0; i < n; ++i) {
    const double lon = lon0 + (lon1 - lon0) * i / (n - 1);
    v.emplace_back(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  }
  return v;
}

void print(const char* what, const SculptDocument& doc) {
  std::printf("%-28s %6d vertices, %6d triangles, %zu operations\n", what, doc.mesh().vertex_count(),
              doc.mesh().triangle_count(), doc.session().frames[doc.current_frame()].operations.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]), 2;
  try {
    const std::string out = argv[1];
    SculptDocument doc;  // an empty session, the engine's default settings
    doc.add_frame_from_base(0);  // keyframe 0: the default sphere
    print("frame 0:", doc);
    doc.apply(make_stroke(BrushType::Clay, 0.15, latitude(0.3, -0.6, 0.6, 8)));
    doc.apply(make_stroke(BrushType::Crease, 0.08, latitude(-0.2, -0.5, 0.5, 8)));
    print("after clay and crease:", doc);
    const TriangleMesh before = doc.mesh().to_triangle_mesh();
    // A freeform stroke: starts on the surface and pulls a horn out of the top.
    doc.apply(make_stroke(BrushType::Drag, 0.2, {{0, 0, 1}, {0, 0, 1.2}, {0, 0, 1.4}, {0.1, 0, 1.6}}));
    print("after drag:", doc);
    doc.undo();  // one step: the mesh is as it was, bit for bit
    print("after undo:", doc);
    std::printf("undo restored the mesh exactly: %s\n", doc.mesh().to_triangle_mesh() == before ? "yes" : "no");

    // Keyframe 12 starts as a copy of keyframe 0 and turns it 40 degrees.
    doc.add_frame_copy(12, 0);
    Manipulation turn;
    turn.op = ManipulationOp::Rotate;
    turn.axis = Vec3::UnitZ();
    turn.angle = 40.0 * M_PI / 180.0;
    doc.apply(turn);
    print("frame 12:", doc);

    // The animation (one morph target per later keyframe when the frames share
    // topology) and the session, which replays to the same shapes.
    const std::string glb = out + "/sculpted.glb";
    write_animation_glb(doc.session(), glb);
    write_session(doc.session(), out + "/sculpted.autosculpt.json");

    std::ifstream f(glb, std::ios::binary);
    char magic[4] = {};
    f.read(magic, 4);
    const TriangleMesh back = read_gltf(glb);  // validates the file; gives the morph targets' base
    const TriangleMesh& first = *doc.session().frames[0].current_mesh;
    std::printf("wrote %s: magic %.4s, %zu vertices and %zu triangles read back, keyframe 0's: %s\n", glb.c_str(),
                magic, back.vertex_count(), back.triangle_count(),
                back.triangles == first.triangles && back.vertex_count() == first.vertex_count() ? "yes" : "no");
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
