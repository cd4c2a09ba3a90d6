// The scripted-user benchmark (the paper's Fig. 21, measured): target
// animations generated in code are authored stroke by stroke as a user would,
// with the autocomplete tools on. Before each target stroke the user looks at
// the brush hint (BrushHintTool: the across-frame hints, plus the within-frame
// repetition's next element, or else the last stroke's mirror image, where
// they do not cover it; in the first frame only the latter) and accepts the hinted stroke
// nearest the stroke they were about to brush when it lies within a
// tolerance of it (same brush, mean distance between the two paths, both
// resampled by arc length, at most `--tolerance` times the target's radius);
// otherwise they brush the target stroke by hand. At the start of a frame the
// manipulation hint is accepted when the shape it suggests lies within 0.1%
// of the bounding-box diagonal of the shape the target manipulations give.
// Target strokes are generated from the document's current shape (surface
// picks), so they adapt to what was accepted before, as a user's would.
// Every frame is sculpted afresh from the base shape (manipulations first,
// then strokes re-brushing the previous frame's with this frame's growth):
// the across-frame repetition the brush hint predicts.
//
// The final shape error compares each frame with the same script authored by
// hand (every operation manual): the mean over frames of the symmetric mean
// vertex-to-surface distance, and the largest vertex-to-surface distance of
// any frame, both in % of the bounding-box diagonal.
//
//   build/bin/bench_scripted_user [--tolerance R] [--quick] [--no-analogous-change] [--no-within-frame]
//                                 [--no-mirror] [--period-frames N] > table.md
//
// --no-analogous-change: the brush hint without
// BrushPredictorOptions::Registration::analogous_change (to measure it).
// --no-within-frame: the across-frame hints alone (BrushHintOptions::within_frame off).
// --no-mirror: without the last stroke's mirror image (BrushHintOptions::mirror off).
// --period-frames N: BrushHintOptions::period_frames (1: hints from F(k-1) only; default 2).
//
// With SCRIPTED_DEBUG set, prints on stderr for every target stroke how many
// hints there were and how far the nearest one was (in the target's radii).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "autosculpt/autocomplete/brush_hint.h"
#include "autosculpt/autocomplete/manipulation_hint.h"
#include "autosculpt/autocomplete/shape_distance.h"
#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/sculpt_document.h"

using namespace autosculpt;

namespace {

// ------------------------------------------------------------ script building blocks
// The surface point where the ray from `origin` along `dir` first meets the current frame.
std::optional<Sample> hit(const SculptDocument& doc, const Vec3& origin, const Vec3& dir, double radius) {
  const SculptMesh& m = doc.mesh();
  auto h = m.pick(origin, dir.normalized());
  if (!h) return std::nullopt;
  const auto t = m.triangle(h->triangle);
  Sample s;
  s.p = h->point;
  s.n = (h->barycentric[0] * m.normal(t[0]) + h->barycentric[1] * m.normal(t[1]) +
         h->barycentric[2] * m.normal(t[2])).normalized();
  if (s.n.dot(dir) > 0) s.n = -s.n;
  s.radius = radius;
  s.pressure = 0.8;
  return s;
}

Stroke stroke_of(BrushType b, double radius, double strength, std::vector<Sample> v) {
  Stroke s;
  s.brush = b;
  s.mode = default_mode(b);
  s.radius = radius;
  s.strength = strength;
  for (Sample& x : v) {
    x.radius = radius;
    x.brush = b;
  }
  s.samples = std::move(v);
  return s;
}

// A freeform pull from where the ray (origin, -dir) meets the surface, `length` along `dir` (+ sideways `bend`).
std::optional<Operation> pull(const SculptDocument& doc, BrushType b, const Vec3& root, const Vec3& dir, double length,
                              double radius, const Vec3& bend = Vec3::Zero()) {
  const Vec3 u = dir.normalized();
  const double far = 4.0 * doc.mesh().bounds().diagonal().norm();
  auto start = hit(doc, root + far * u, -u, radius);
  if (!start) return std::nullopt;
  std::vector<Sample> v{*start};
  for (int i = 1; i <= 4; ++i) {
    Sample s = *start;
    const double f = i / 4.0;
    s.p = start->p + f * length * u + f * f * bend;
    v.push_back(s);
  }
  return Operation(stroke_of(b, radius, 0.5, v));
}

// A surface stroke through the points seen from `center` + far * d for each direction d.
std::optional<Operation> across(const SculptDocument& doc, BrushType b, double radius, double strength, const Vec3& center,
                                const std::vector<Vec3>& dirs) {
  const double far = 4.0 * doc.mesh().bounds().diagonal().norm();
  std::vector<Sample> v;
  for (const Vec3& d : dirs) {
    auto s = hit(doc, center + far * d.normalized(), -d.normalized(), radius);
    if (!s) return std::nullopt;
    v.push_back(*s);
  }
  return Operation(stroke_of(b, radius, strength, v));
}

Operation translate(const Vec3& t) {
  Manipulation m;
  m.op = ManipulationOp::Translate;
  m.translation = t;
  return m;
}

Operation rotate(const Vec3& axis, double angle) {
  Manipulation m;
  m.op = ManipulationOp::Rotate;
  m.axis = axis.normalized();
  m.angle = angle;
  return m;
}

using Target = std::function<std::optional<Operation>(const SculptDocument&)>;

struct FrameScript {
  bool copy = true;  ///< a copy of the previous frame (else: a fresh start shape)
  std::vector<Target> ops;
};

struct Sequence {
  std::string name;
  TriangleMesh base;
  std::vector<FrameScript> frames;
};

// Where the body is in frame k: x -> R x + T (rotation about the base shape's
// centre, the origin, then translation); the frame's manipulations put it there.
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 T = Vec3::Zero();
  Vec3 operator()(const Vec3& p) const { return R * p + T; }
};

Pose pose_of(double angle_z, const Vec3& t) {
  Pose p;
  p.R = Eigen::AngleAxisd(angle_z, Vec3::UnitZ()).toRotationMatrix();
  p.T = t;
  return p;
}

// Every frame is sculpted afresh from the base shape, as the paper's users
// do: the manipulations pose the body, then the strokes (given in the body's
// frame) re-brush the previous frame's with the growth of this one.
FrameScript posed_frame(const Pose& pose, double angle_z) {
  FrameScript f;
  f.copy = false;
  if (angle_z != 0.0) f.ops.push_back([angle_z](const SculptDocument&) { return rotate(Vec3::UnitZ(), angle_z); });
  if (pose.T.norm() > 0) f.ops.push_back([t = pose.T](const SculptDocument&) { return translate(t); });
  return f;
}

Target body_pull(const Pose& pose, BrushType b, const Vec3& root, const Vec3& dir, double length, double radius,
                 const Vec3& bend = Vec3::Zero()) {
  return [=](const SculptDocument& d) { return pull(d, b, pose(root), pose.R * dir, length, radius, pose.R * bend); };
}

Target body_across(const Pose& pose, BrushType b, double radius, double strength, const Vec3& center,
                   const std::vector<Vec3>& dirs) {
  std::vector<Vec3> w;
  for (const Vec3& x : dirs) w.push_back(pose.R * x);
  return [=](const SculptDocument& d) { return across(d, b, radius, strength, pose(center), w); };
}

// ------------------------------------------------------------ the four animations
Sequence growing_tree(int frames) {
  Sequence q{"growing tree", make_icosphere(4), {}};
  for (int k = 0; k < frames; ++k) {
    const double sway = 0.05 * k;
    const Pose pose = pose_of(sway, Vec3::Zero());
    FrameScript f = posed_frame(pose, sway);
    // The trunk, longer every frame; then the branches, each growing, a new one every frame.
    f.ops.push_back(body_pull(pose, BrushType::Drag, Vec3::Zero(), Vec3(0, 0, 1), 0.9 + 0.25 * k, 0.35));
    for (int b = 0; b <= k; ++b) {
      const double phi = 2.4 * b;
      const Vec3 u = Vec3(std::cos(phi), std::sin(phi), 0.6).normalized();
      f.ops.push_back(body_pull(pose, BrushType::Drag, Vec3(0, 0, 0.6 + 0.3 * b), u, 0.35 + 0.12 * (k - b), 0.2));
    }
    f.ops.push_back(body_across(pose, BrushType::Clay, 0.3, 0.5, Vec3::Zero(), {Vec3(0.1, 0, 1), Vec3(-0.1, 0.05, 1)}));
    q.frames.push_back(std::move(f));
  }
  return q;
}

Sequence tadpole(int frames) {
  Sequence q{"tadpole sprouting legs", make_icosphere(4), {}};
  for (int k = 0; k < frames; ++k) {
    const Pose pose = pose_of(0.0, Vec3(0.5 * k, 0, 0));
    FrameScript f = posed_frame(pose, 0.0);
    // The tail (shrinking late), swaying; the eyes.
    const double tail = k < 4 ? 1.2 : 1.2 - 0.3 * (k - 3);
    f.ops.push_back(body_pull(pose, BrushType::Drag, Vec3::Zero(), Vec3(-1, 0, 0), tail, 0.45,
                              Vec3(0, (k % 2 ? 0.3 : -0.3), 0)));
    for (double y : {0.4, -0.4})
      f.ops.push_back(body_across(pose, BrushType::Draw, 0.2, 1.0, Vec3::Zero(), {Vec3(0.8, y, 0.6), Vec3(0.8, y * 1.1, 0.6)}));
    // Hind legs from frame 1, front legs from frame 3, longer every frame.
    for (int leg = 0; leg < 4; ++leg) {
      const int from = leg < 2 ? 1 : 3;
      if (k < from) continue;
      const double side = leg % 2 ? -1.0 : 1.0;
      const double x = leg < 2 ? -0.4 : 0.5;
      f.ops.push_back(body_pull(pose, BrushType::SnakeHook, Vec3(x, 0, 0), Vec3(0.1, side, -0.8).normalized(),
                                0.3 + 0.15 * (k - from), 0.22));
    }
    q.frames.push_back(std::move(f));
  }
  return q;
}

Sequence jellyfish(int frames) {
  Sequence q{"jellyfish pulsing while drifting", make_icosphere(4), {}};
  for (int k = 0; k < frames; ++k) {
    const Pose pose = pose_of(0.0, Vec3(0.15 * k, 0, 0.35 * k));
    FrameScript f = posed_frame(pose, 0.0);
    f.ops.push_back(body_across(pose, BrushType::Flatten, 0.6, 1.0, Vec3::Zero(), {Vec3(0.3, 0, -1), Vec3(-0.3, 0, -1)}));
    // The bell pulses: its rim inflated more or less every other frame.
    const double pulse = k % 2 ? 0.3 : 0.7;
    for (int r = 0; r < 4; ++r) {
      const double phi = M_PI / 2 * r + 0.3;
      f.ops.push_back(body_across(pose, BrushType::Inflate, 0.35, pulse, Vec3::Zero(),
                                  {Vec3(std::cos(phi), std::sin(phi), 0.1), Vec3(std::cos(phi + 0.5), std::sin(phi + 0.5), 0.1)}));
    }
    // Tentacles, swaying and growing.
    for (int t = 0; t < 4; ++t) {
      const double phi = M_PI / 2 * t + M_PI / 4;
      const Vec3 root(0.5 * std::cos(phi), 0.5 * std::sin(phi), 0);
      const Vec3 sway = 0.15 * (k % 2 ? 1.0 : -1.0) * Vec3(-std::sin(phi), std::cos(phi), 0);
      f.ops.push_back(body_pull(pose, BrushType::Drag, root, Vec3(0, 0, -1), 0.7 + 0.1 * k, 0.18, sway));
    }
    q.frames.push_back(std::move(f));
  }
  return q;
}

Sequence bumps(int frames) {
  TriangleMesh body = make_icosphere(4);
  for (Vec3& p : body.positions) p.x() *= 2.0;
  body.compute_vertex_normals();
  Sequence q{"row of bumps spreading over a moving body", body, {}};
  for (int k = 0; k < frames; ++k) {
    const Pose pose = pose_of(0.15 * k, Vec3(0.4 * k, 0, 0.1 * k));
    FrameScript f = posed_frame(pose, 0.15 * k);
    for (int b = 0; b < 3 + k; ++b) {
      const double x = -1.6 + 0.45 * b;
      f.ops.push_back(body_across(pose, BrushType::Draw, 0.22, 0.8, Vec3(x, 0, 0), {Vec3(0, 1, 0.35), Vec3(0.08, 1, 0.25)}));
    }
    q.frames.push_back(std::move(f));
  }
  return q;
}

// ------------------------------------------------------------ the scripted user
double path_distance(const Stroke& a, const Stroke& b) { return autosculpt::path_distance(a.samples, b.samples); }

struct Tally {
  int manual = 0, autocompleted = 0, manip_manual = 0, manip_auto = 0, skipped = 0;
  double hint_ms = 0;
  int hint_updates = 0;
};

void add_frame(SculptDocument& doc, const Sequence& q, int k) {
  if (k > 0 && q.frames[static_cast<std::size_t>(k)].copy) doc.add_frame_copy(4 * k, 4 * (k - 1));
  else doc.add_frame_from_mesh(4 * k, q.base);
}

// Authors `q`; with `assist`, accepting hints as described at the top.
SculptDocument author(const Sequence& q, bool assist, double tolerance, Tally& tally, const BrushHintOptions& options) {
  SculptDocument doc;
  BrushHintTool tool(options);
  for (int k = 0; k < static_cast<int>(q.frames.size()); ++k) {
    add_frame(doc, q, k);
    const FrameScript& f = q.frames[static_cast<std::size_t>(k)];
    std::size_t i = 0;
    // Leading manipulations: the manipulation hint first.
    std::vector<Operation> manips;
    while (i < f.ops.size()) {
      std::optional<Operation> op = f.ops[i](doc);
      if (!op || !std::holds_alternative<Manipulation>(*op)) break;
      manips.push_back(*op);
      ++i;
    }
    if (!manips.empty()) {
      bool accepted = false;
      if (assist) {
        const ManipulationHintResult h = manipulation_hint(doc.session(), doc.current_frame());
        if (!h.suggestion.empty()) {
          SculptMesh target(*doc.session().frames[static_cast<std::size_t>(doc.current_frame())].start_mesh);
          for (const Operation& m : manips) apply_manipulation(target, std::get<Manipulation>(m));
          const TriangleMesh t = target.to_triangle_mesh();
          double err = 0;
          for (std::size_t v = 0; v < t.positions.size(); ++v)
            err = std::max(err, (t.positions[v] - h.initial_shape.positions[v]).norm());
          if (err <= 1e-3 * t.bounding_box().diagonal().norm()) {
            accept(doc, h.suggestion);
            tally.manip_auto += static_cast<int>(manips.size());
            accepted = true;
          }
        }
      }
      if (!accepted) {
        for (const Operation& m : manips) doc.apply(m);
        tally.manip_manual += static_cast<int>(manips.size());
      }
    }
    for (; i < f.ops.size(); ++i) {
      std::optional<Operation> op = f.ops[i](doc);
      if (!op) {
        ++tally.skipped;
        continue;
      }
      if (std::holds_alternative<Manipulation>(*op)) {
        doc.apply(*op);
        ++tally.manip_manual;
        continue;
      }
      const Stroke& target = std::get<Stroke>(*op);
      if (assist) {
        const auto t0 = std::chrono::steady_clock::now();
        const Suggestion& sg = tool.update(doc);
        tally.hint_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        ++tally.hint_updates;
        int best = -1;
        double best_d = tolerance * target.radius;
        for (std::size_t h = 0; h < sg.strokes.size(); ++h) {
          if (sg.strokes[h].stroke.brush != target.brush) continue;
          const double d = path_distance(sg.strokes[h].stroke, target);
          if (d <= best_d) {
            best_d = d;
            best = static_cast<int>(h);
          }
        }
        if (std::getenv("SCRIPTED_DEBUG")) {
          double nearest = 1e300;
          for (const SuggestedStroke& h : sg.strokes)
            if (h.stroke.brush == target.brush) nearest = std::min(nearest, path_distance(h.stroke, target));
          if (nearest < 1e300)
            std::fprintf(stderr, "%s frame %d op %zu: %zu hints, nearest of its brush %.2f radii (conf %.2f);", q.name.c_str(),
                         k, i, sg.strokes.size(), nearest / target.radius,
                         sg.strokes.empty() ? 0.0 : sg.strokes[0].confidence);
          else
            std::fprintf(stderr, "%s frame %d op %zu: %zu hints, none of its brush;", q.name.c_str(), k, i, sg.strokes.size());
          // The pairs behind the hint (current stroke -> source stroke) and each hint's source.
          std::fprintf(stderr, " pairs");
          for (const StrokeMatch& m : tool.hints().matches) std::fprintf(stderr, " %llu->%llu", (unsigned long long)m.stroke, (unsigned long long)m.source);
          std::fprintf(stderr, "; hinted sources");
          for (const StrokeHint& h : tool.hints().hints) std::fprintf(stderr, " %llu", (unsigned long long)h.source);
          std::fprintf(stderr, "\n");
        }
        if (best >= 0) {
          accept(doc, sg, {static_cast<std::size_t>(best)});
          ++tally.autocompleted;
          continue;
        }
      }
      doc.apply(*op);
      ++tally.manual;
    }
  }
  return doc;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  double tolerance = 0.5;
  BrushHintOptions options;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    else if (std::strcmp(argv[i], "--no-analogous-change") == 0) options.predictor.registration.analogous_change = false;
    else if (std::strcmp(argv[i], "--no-within-frame") == 0) options.within_frame = false;
    else if (std::strcmp(argv[i], "--no-mirror") == 0) options.mirror = false;
    else if (std::strcmp(argv[i], "--period-frames") == 0 && i + 1 < argc) options.period_frames = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--tolerance") == 0 && i + 1 < argc) tolerance = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_scripted_user [--tolerance R] [--quick] [--no-analogous-change] [--no-within-frame] [--no-mirror] [--period-frames N]\n");
      return 2;
    }
  }
  const int frames = quick ? 3 : 6;
  const std::vector<Sequence> seqs = {growing_tree(frames), tadpole(frames), jellyfish(frames), bumps(frames)};
  std::printf("Scripted user: a hinted stroke is accepted when its path lies within %.2g brush radii of the next\n"
              "target stroke (mean distance, arc-length resampled), otherwise the target is brushed by hand.\n"
              "Shape error: authored with hints vs authored by hand, %% of the bounding-box diagonal.\n\n",
              tolerance);
  std::printf("| sequence | frames | strokes | manual | autocompleted | %% autocompleted | manipulations manual / hinted | "
              "shape error mean | shape error max | hint update (mean) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---|---:|---:|---:|\n");
  int all_manual = 0, all_auto = 0;
  for (const Sequence& q : seqs) {
    try {
      Tally ref_tally, tally;
      const SculptDocument ref = author(q, false, tolerance, ref_tally, options);
      const SculptDocument got = author(q, true, tolerance, tally, options);
      double mean = 0, worst = 0;
      for (int k = 0; k < got.frame_count(); ++k) {
        const ShapeDistance d = shape_distance(got.mesh(k).to_triangle_mesh(), ref.mesh(k).to_triangle_mesh());
        mean += 100.0 * d.mean / d.diagonal / got.frame_count();
        worst = std::max(worst, 100.0 * d.max / d.diagonal);
      }
      const int strokes = tally.manual + tally.autocompleted;
      std::printf("| %s | %d | %d | %d | %d | %.0f%% | %d / %d | %.2f%% | %.2f%% | %.0f ms |\n", q.name.c_str(),
                  got.frame_count(), strokes, tally.manual, tally.autocompleted,
                  strokes ? 100.0 * tally.autocompleted / strokes : 0.0, tally.manip_manual, tally.manip_auto, mean, worst,
                  tally.hint_updates ? tally.hint_ms / tally.hint_updates : 0.0);
      std::fflush(stdout);
      all_manual += tally.manual;
      all_auto += tally.autocompleted;
    } catch (const Error& e) {
      std::printf("| %s | failed: %s | | | | | | | | |\n", q.name.c_str(), e.what());
    }
  }
  std::printf("\nTotal: %d manual, %d autocompleted strokes (%.0f%% autocompleted).\n", all_manual, all_auto,
              all_manual + all_auto ? 100.0 * all_auto / (all_manual + all_auto) : 0.0);
  return 0;
}
