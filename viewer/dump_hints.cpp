// App::dump_hints: what the viewer shows, as JSON for the display tests
// (hinted samples and clone gestures with their screen positions, status
// lines, GPU upload and timing figures). Drawing-side only: it reads the
// editor and the camera, it decides nothing.
#include <nlohmann/json.hpp>

#include "app.h"
#include "autosculpt/io/atomic_file.h"

namespace autosculpt::viewer {

void App::dump_hints(const std::string& path) {
  using nlohmann::json;
  json out;
  out["width"] = win_w_;
  out["height"] = win_h_;
  json hints = json::array();
  const int pos = editor_.doc().current_frame();
  if (const Suggestion* s = editor_.suggestions().active(); s && s->frame == pos) {
    const SculptMesh& m = editor_.doc().mesh();
    for (const SuggestedStroke& st : s->strokes) {
      json h;
      h["brush"] = std::string(to_string(st.stroke.brush));
      json samples = json::array();
      for (const Sample& p : st.stroke.samples) {
        const double r = p.has_radius && p.radius > 0 ? p.radius : st.stroke.radius;
        const Vec3 lifted = p.p + p.n * (0.3 * r);  // where the ribbon is drawn
        Vec3 sc;
        bool visible = camera_.project(lifted, width_, height_, sc) && sc.x() >= 0 && sc.y() >= 0 &&
                       sc.x() < width_ && sc.y() < height_;
        if (visible) {  // not hidden by the shape
          const Vec3 eye = camera_.eye();
          const Vec3 d = lifted - eye;
          const auto hit = m.pick(eye, d.normalized(), d.norm());
          if (hit && hit->t < d.norm() - 1e-3 * r) visible = false;
        }
        samples.push_back({{"world", {lifted.x(), lifted.y(), lifted.z()}},
                           {"screen", {sc.x() + canvas_x_, sc.y() + canvas_y_}},
                           {"visible", visible}});
      }
      h["samples"] = samples;
      hints.push_back(h);
    }
  }
  out["hints"] = hints;
  out["suggestion_status"] = editor_.suggestion_status();  // what the autocomplete panel says
  out["status"] = editor_.status();
  {  // the clone gestures drawn on this frame (screen positions, as the hints) and what a push would add
    const int here = pos >= 0 ? editor_.doc().structure().frames[static_cast<std::size_t>(pos)].index : -1;
    json gestures = json::object();
    for (const auto& [name, g] : {std::pair<const char*, const std::optional<CloneGesture>*>{"source", &clone.source},
                                  {"target", &clone.target}}) {
      if (!*g || (*g)->frame != here) continue;
      json pts = json::array();
      for (const Vec3& p : (*g)->points) {
        Vec3 sc;
        const bool vis = camera_.project(p, width_, height_, sc);
        pts.push_back({{"world", {p.x(), p.y(), p.z()}}, {"screen", {sc.x() + canvas_x_, sc.y() + canvas_y_}}, {"visible", vis}});
      }
      gestures[name] = pts;
    }
    out["clone_gestures"] = gestures;
    out["clone_marked"] = editor_.clone_marked().size();
    json pushed = json::array();
    for (const auto& [index, n] : editor_.pushed_counts()) pushed.push_back({{"frame", index}, {"strokes", n}});
    out["push"] = pushed;
  }
  const UploadStats* u = current_upload_stats();
  out["gpu"] = {{"last_partial_bytes", last_partial_.bytes}, {"last_partial_ranges", last_partial_.ranges},
                {"total_bytes", u ? u->total_bytes : 0},
                {"full_bytes", editor_.doc().current_frame() >= 0
                                   ? editor_.doc().mesh().vertex_count() * 24 + editor_.doc().mesh().triangle_count() * 12
                                   : 0}};
  out["timing_ms"] = {{"last_frame", last_frame_ms_}, {"last_commit", editor_.timing().last_commit_ms},
                      {"last_suggestion", editor_.timing().last_suggestion_ms}, {"last_preview_segment", editor_.timing().last_preview_ms}};
  out["status"] = editor_.status();
  out["triangles"] = pos >= 0 ? editor_.doc().mesh().triangle_count() : 0;
  out["dyntopo_detail"] = editor_.doc().options().dyntopo.detail;
  out["frame"] = pos >= 0 ? editor_.doc().structure().frames[static_cast<std::size_t>(pos)].index : -1;
  write_file_atomically(path, out.dump(1) + "\n");
}

}  // namespace autosculpt::viewer
