// Tests of autosculpt-viewer in a real X server (run under xvfb-run -a with
// Mesa's llvmpipe): the pictures it draws, scripts, tablet events, bad input,
// and recovery after kill -9. Each test runs the viewer binary as a user
// would and checks pixels of its screenshots or the sessions it saves.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stb/stb_image.h>
#include <thread>

#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "autosculpt/editing/journal.h"
#include "viewer_test_util.h"

using namespace autosculpt;
using nlohmann::json;

namespace {

const std::string kDemo = std::string(AUTOSCULPT_SOURCE_DIR) + "/examples/sessions/demo.autosculpt.json";

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> px;  // RGB
  const unsigned char* at(int x, int y) const { return &px[(static_cast<std::size_t>(y) * w + x) * 3]; }
};

Image load_png(const std::string& path) {
  Image im;
  int n = 0;
  unsigned char* data = stbi_load(path.c_str(), &im.w, &im.h, &n, 3);
  REQUIRE(data != nullptr);
  im.px.assign(data, data + static_cast<std::size_t>(im.w) * im.h * 3);
  stbi_image_free(data);
  return im;
}

// The viewer's background colour (0.20, 0.21, 0.23) in 8 bits.
bool background(const unsigned char* p) {
  return std::abs(p[0] - 51) <= 3 && std::abs(p[1] - 54) <= 3 && std::abs(p[2] - 59) <= 3;
}
bool yellow(const unsigned char* p) { return p[0] > 110 && p[1] > 90 && p[2] < 0.6 * p[0] && p[0] - p[2] > 60; }
bool greyish(const unsigned char* p) {
  return std::abs(p[0] - p[1]) < 12 && std::abs(p[1] - p[2]) < 14 && !background(p);
}

std::string write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read_session_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string copy_demo(const std::string& dir) { return write_text(dir + "/demo.autosculpt.json", read_session_text(kDemo)); }

// Runs the viewer with `args`; returns its exit code, stderr in *err.
int run_viewer(const std::vector<std::string>& args, std::string* err = nullptr, const std::string& dir = "/tmp") {
  const std::string log = dir + "/viewer-stderr.txt";
  std::string cmd = std::string("'") + AUTOSCULPT_VIEWER + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " 2>'" + log + "'";
  const int status = std::system(cmd.c_str());
  if (err) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    *err = ss.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  return json::parse(in);
}

// Fraction of the visible hinted samples (from dump_hints) whose pixel (or a
// neighbour within 2 pixels) passes `test`.
double fraction_at_hints(const Image& im, const json& dump, bool (*test)(const unsigned char*), int* count = nullptr) {
  int visible = 0, hits = 0;
  for (const auto& h : dump["hints"])
    for (const auto& s : h["samples"]) {
      if (!s["visible"].get<bool>()) continue;
      const int x = static_cast<int>(s["screen"][0].get<double>()), y = static_cast<int>(s["screen"][1].get<double>());
      if (x < 2 || y < 2 || x >= im.w - 2 || y >= im.h - 2) continue;
      ++visible;
      bool hit = false;
      for (int dy = -2; dy <= 2 && !hit; ++dy)
        for (int dx = -2; dx <= 2 && !hit; ++dx) hit = test(im.at(x + dx, y + dy));
      hits += hit;
    }
  if (count) *count = visible;
  return visible ? static_cast<double>(hits) / visible : 0.0;
}

}  // namespace

TEST_CASE("the shape is drawn, centred and lit", "[shape]") {
  const std::string dir = viewer_test::scratch_dir("shape");
  const std::string session = copy_demo(dir);
  const std::string png = dir + "/shape.png";
  std::string err;
  REQUIRE(run_viewer({session, "--screenshot", png, "--frames", "2", "--size", "400x300", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const Image im = load_png(png);
  REQUIRE(im.w == 400);
  REQUIRE(im.h == 300);
  // Corners are background, the centre is the shape.
  CHECK(background(im.at(2, 2)));
  CHECK(background(im.at(397, 297)));
  CHECK_FALSE(background(im.at(200, 150)));
  // The shape's pixels: a box around the centre filling a good part of the view.
  int x0 = im.w, x1 = -1, y0 = im.h, y1 = -1, n = 0;
  double sum = 0, sum2 = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) {
      const unsigned char* p = im.at(x, y);
      if (background(p)) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      const double l = 0.3 * p[0] + 0.6 * p[1] + 0.1 * p[2];
      sum += l, sum2 += l * l, ++n;
    }
  REQUIRE(n > 0);
  CHECK(y1 - y0 > 0.4 * im.h);
  CHECK(y1 - y0 < im.h);
  CHECK(std::abs((x0 + x1) / 2.0 - im.w / 2.0) < 0.15 * im.w);
  CHECK(std::abs((y0 + y1) / 2.0 - im.h / 2.0) < 0.15 * im.h);
  // Per-vertex-normal lighting: brightness varies over the shape.
  const double mean = sum / n, sd = std::sqrt(std::max(sum2 / n - mean * mean, 0.0));
  CHECK(sd > 8.0);
  CHECK(mean > 60.0);
}

TEST_CASE("hints appear yellow where predicted after a scripted stroke and A turns them into geometry", "[hints]") {
  const std::string dir = viewer_test::scratch_dir("hints");
  const std::string session = copy_demo(dir);
  // The demo's last frame (4) has 3 of frame 0's 6 strokes: the predictor hints the rest.
  write_text(dir + "/hints.script",
             "tool none\n"
             "screenshot " + dir + "/none.png\n"
             "tool across\n"
             "brush smooth\n"
             "radius 0.02\n"
             "stroke screen 200 200, 215 202, 230 204, 245 206\n"
             "wait_hints\n"
             "dump_hints " + dir + "/hints.json\n"
             "key tab\n"
             "dump_hints " + dir + "/alternative.json\n"
             "key shift+tab\n"
             "screenshot " + dir + "/hints.png\n"
             "key a\n"
             "wait_hints\n"
             "dump_hints " + dir + "/after.json\n"
             "screenshot " + dir + "/accepted.png\n"
             "save " + dir + "/out.autosculpt.json\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/hints.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const json hints = read_json(dir + "/hints.json");
  REQUIRE(hints["hints"].size() > 0);
  // Tab cycles to another alternative (the baseline): other hinted samples.
  const json alternative = read_json(dir + "/alternative.json");
  REQUIRE(alternative["hints"].size() > 0);
  CHECK(alternative["hints"] != hints["hints"]);
  const Image none = load_png(dir + "/none.png"), shown = load_png(dir + "/hints.png"),
              accepted = load_png(dir + "/accepted.png");
  int visible = 0;
  const double yellow_shown = fraction_at_hints(shown, hints, yellow, &visible);
  const double yellow_before = fraction_at_hints(none, hints, yellow);
  const double yellow_after = fraction_at_hints(accepted, hints, yellow);
  INFO("visible hinted samples " << visible << ", yellow before " << yellow_before << ", shown " << yellow_shown
                                 << ", after A " << yellow_after);
  REQUIRE(visible >= 5);
  CHECK(yellow_shown > 0.8);
  CHECK(yellow_before < 0.05);
  CHECK(yellow_after < 0.3);
  // The hinted strokes are geometry now: pixels under them changed from the picture without hints.
  double diff = 0;
  int m = 0;
  for (const auto& h : hints["hints"])
    for (const auto& s : h["samples"]) {
      if (!s["visible"].get<bool>()) continue;
      const int x = static_cast<int>(s["screen"][0].get<double>()), y = static_cast<int>(s["screen"][1].get<double>());
      for (int k = 0; k < 3; ++k) diff += std::abs(int(none.at(x, y)[k]) - int(accepted.at(x, y)[k]));
      ++m;
    }
  CHECK(diff / std::max(m, 1) > 6.0);
  // The saved session records them as hints, after the manual smoothing stroke.
  const Session out = read_session(dir + "/out.autosculpt.json");
  const auto strokes = out.frames.back().strokes();
  int hinted = 0;
  for (const Stroke* s : strokes) hinted += s->origin == StrokeOrigin::Hint;
  CHECK(hinted == static_cast<int>(hints["hints"].size()));
  CHECK(strokes.size() == 3 + 1 + hints["hints"].size());
  // The stroke went to the GPU as a partial update.
  const json& gpu = hints["gpu"];
  CHECK(gpu["last_partial_bytes"].get<double>() > 0);
  CHECK(gpu["last_partial_bytes"].get<double>() < gpu["full_bytes"].get<double>());
}

TEST_CASE("the selection brush accepts only the hints it passes over and undo and redo take whole steps", "[select]") {
  const std::string dir = viewer_test::scratch_dir("select");
  const std::string session = copy_demo(dir);
  std::string err;
  // First the hints and where they are on screen.
  write_text(dir + "/look.script", "wait_hints\ndump_hints " + dir + "/hints.json\n");
  REQUIRE(run_viewer({session, "--script", dir + "/look.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  const json hints = read_json(dir + "/hints.json");
  REQUIRE(hints["hints"].size() >= 2);
  // A selection stroke along the visible samples of the first hint only.
  std::string path;
  for (const auto& s : hints["hints"][0]["samples"]) {
    if (!s["visible"].get<bool>()) continue;
    path += (path.empty() ? "" : ", ") + std::to_string(s["screen"][0].get<double>()) + " " +
            std::to_string(s["screen"][1].get<double>());
  }
  REQUIRE(path.find(',') != std::string::npos);
  // While the selection brush is down over the first hint, that hint turns blue.
  std::string drag;
  {
    std::istringstream pts(path);
    std::string pt;
    bool first = true;
    while (std::getline(pts, pt, ',')) {
      drag += std::string(first ? "mouse down " : "mouse move ") + pt + "\n";
      first = false;
    }
  }
  write_text(dir + "/hover.script", "wait_hints\nbrush select\nradius 0.01\n" + drag + "screenshot " + dir +
                                        "/hover.png\n");
  REQUIRE(run_viewer({session, "--script", dir + "/hover.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  {
    const Image hover = load_png(dir + "/hover.png");
    json first_hint = hints;
    first_hint["hints"] = json::array({hints["hints"][0]});
    auto blue = [](const unsigned char* p) { return p[2] > 140 && p[2] > p[0] + 50 && p[2] > p[1] + 20; };
    CHECK(fraction_at_hints(hover, first_hint, blue) > 0.6);
    CHECK(fraction_at_hints(hover, first_hint, yellow) < 0.4);
  }
  write_text(dir + "/select.script",
             "wait_hints\nbrush select\nradius 0.01\nstroke screen " + path + "\n"
             "save " + dir + "/selected.autosculpt.json\n"
             "key ctrl+z\nsave " + dir + "/undone.autosculpt.json\n"
             "key ctrl+shift+z\nsave " + dir + "/redone.autosculpt.json\n"
             "wait_hints\nkey a\nsave " + dir + "/all.autosculpt.json\n"
             "key ctrl+z\nsave " + dir + "/all-undone.autosculpt.json\n");
  REQUIRE(run_viewer({session, "--script", dir + "/select.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  auto hinted = [](const std::string& path) {
    int n = 0;
    const Session session = read_session(path);  // the strokes point into it
    for (const Stroke* s : session.frames.back().strokes()) n += s->origin == StrokeOrigin::Hint;
    return n;
  };
  const int selected = hinted(dir + "/selected.autosculpt.json");
  CHECK(selected >= 1);
  CHECK(selected < static_cast<int>(hints["hints"].size()));
  CHECK(hinted(dir + "/undone.autosculpt.json") == 0);
  CHECK(hinted(dir + "/redone.autosculpt.json") == selected);
  const int all = hinted(dir + "/all.autosculpt.json");
  CHECK(all > selected);
  CHECK(hinted(dir + "/all-undone.autosculpt.json") == selected);  // accept-all is one step
}

TEST_CASE("frames, import and glTF export from a script", "[files]") {
  const std::string dir = viewer_test::scratch_dir("files");
  const std::string session = copy_demo(dir);
  write_text(dir + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  write_text(dir + "/files.script",
             "tool none\n"
             "add_frame copy 8\n"
             "add_frame base 12\n"
             "frame 0\n"
             "frame 8\n"
             "manipulate translate\n"
             "mouse down 160 120\nmouse move 200 120\nmouse up 240 120\n"
             "manipulate scale\n"
             "mouse down 160 120\nmouse up 160 100\n"
             "import " + dir + "/tri.obj\n"
             "export " + dir + "/anim.glb\n"
             "save\n"
             "open " + dir + "/second.autosculpt.json\n"
             "add_frame base 20\n"
             "save\n");
  write_text(dir + "/second.autosculpt.json", read_session_text(kDemo));
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/files.script", "--size", "320x240", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const Session s = read_session(session);
  REQUIRE(s.frames.size() == 5);
  CHECK(s.frames[2].index == 8);
  CHECK(s.frames[2].start.kind == StartShape::Kind::Copy);
  CHECK(s.frames[2].start.copy_of == 4);
  // The drags made a translation (sideways on screen: along the camera's right) and a scale up.
  const auto manips = s.frames[2].manipulations();
  REQUIRE(manips.size() == 2);
  CHECK(manips[0]->op == ManipulationOp::Translate);
  CHECK(manips[0]->translation.norm() > 0.1);
  CHECK(std::abs(manips[0]->translation.z()) < 1e-9);  // the view's right vector is horizontal
  CHECK(manips[1]->op == ManipulationOp::Scale);
  CHECK(manips[1]->factor.x() > 1.0);
  CHECK(s.frames[3].start.kind == StartShape::Kind::Base);
  CHECK(s.frames[4].start.kind == StartShape::Kind::Mesh);
  CHECK(s.frames[4].start_mesh->triangle_count() == 4);
  std::ifstream glb(dir + "/anim.glb", std::ios::binary);
  char magic[4] = {};
  glb.read(magic, 4);
  CHECK(std::string(magic, 4) == "glTF");
  // Saved: no journal left.
  CHECK_FALSE(editing::read_journal(editing::journal_path(session)));
  // The second session was opened in the same run and got its own frame.
  CHECK(read_session(dir + "/second.autosculpt.json").frames.size() == 3);
}

TEST_CASE("add frame from the manipulation hint repeats the frames' constant motion", "[manipulation]") {
  const std::string dir = viewer_test::scratch_dir("manipulation");
  const std::string session = copy_demo(dir);
  // Frames 8 and 12 copy the frame before and move it by the same drag: a
  // constant velocity, so the hint for frame 16 is that translation again.
  const std::string drag = "manipulate translate\nmouse down 160 120\nmouse move 190 120\nmouse up 220 120\n";
  write_text(dir + "/m.script", "tool none\nadd_frame copy 8\nframe 8\n" + drag + "add_frame copy 12\nframe 12\n" + drag +
                                    "add_frame manipulation 16\nwait_hints\nsave\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/m.script", "--size", "320x240", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const Session s = read_session(session);
  REQUIRE(s.frames.size() == 5);
  REQUIRE(s.frames[3].manipulations().size() == 1);
  const Vec3 step = s.frames[3].manipulations()[0]->translation;
  REQUIRE(step.norm() > 0.05);
  CHECK((s.frames[2].manipulations()[0]->translation - step).norm() < 1e-9 * step.norm() + 1e-12);
  CHECK(s.frames[4].index == 16);
  CHECK(s.frames[4].start.kind == StartShape::Kind::Copy);
  CHECK(s.frames[4].start.copy_of == 12);
  // The hint's motion, as manipulations with the hint origin; their composed
  // map moves the frame's start by `step` (any pivot: a pure translation).
  const auto manips = s.frames[4].manipulations();
  REQUIRE_FALSE(manips.empty());
  Eigen::Affine3d map = Eigen::Affine3d::Identity();
  const auto& pts = s.frames[4].start_mesh->positions;
  Vec3 c = Vec3::Zero(), lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) {
    c += p / static_cast<double>(pts.size());
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double size = (hi - lo).norm();
  for (const Manipulation* m : manips) {
    CHECK(m->origin == StrokeOrigin::Hint);
    map = m->transform(map * c) * map;
  }
  for (const Vec3& p : {c, Vec3(c + Vec3(size, 0, 0)), Vec3(c + Vec3(0, 0, size))})
    CHECK((map * p - (p + step)).norm() < 1e-6 * size);
  CHECK(s.frames[4].strokes().empty());
}

// Light purple: blue highest, red above green by a margin (the shape's grey has them equal).
bool purple(const unsigned char* p) { return p[2] > p[0] && p[0] > p[1] + 12 && p[2] > p[1] + 25; }

TEST_CASE("the in-betweens slider gives that many light-purple interpolated frames; the panel says why when it cannot", "[interpolation]") {
  const std::string dir = viewer_test::scratch_dir("interpolation");
  const std::string session = copy_demo(dir);  // frames 0 (base) and 4 (a copy of 0 with strokes)
  const Session before = read_session(session);
  // Five in-betweens do not fit between 0 and 4: nothing is added, the dump says why.
  write_text(dir + "/i.script", "tool interpolation\nframe 0\ninbetweens 5\nwait_hints\ndump_hints " + dir +
                                    "/five.json\nkey a\nscreenshot " + dir + "/key0.png\ninbetweens 3\nwait_hints\n"
                                    "key a\nframe 2\nscreenshot " + dir + "/mid.png\nsave\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/i.script", "--size", "320x240", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  json five;
  std::ifstream(dir + "/five.json") >> five;
  CHECK(five["suggestion_status"].get<std::string>().find("room for 3") != std::string::npos);
  const Session s = read_session(session);
  REQUIRE(s.frames.size() == 5);
  for (int k = 1; k <= 3; ++k) {
    const Keyframe& f = s.frames[static_cast<std::size_t>(k)];
    CHECK(f.index == k);
    CHECK(f.start.kind == StartShape::Kind::Copy);
    CHECK(f.start.copy_of == 0);
    REQUIRE_FALSE(f.operations.empty());
    for (const Operation& op : f.operations)
      CHECK(std::visit([](const auto& o) { return o.origin; }, op) == StrokeOrigin::Interpolation);
  }
  // The middle in-between did part of frame 4's work: its shape lies between frames 0 and 4.
  const auto& p0 = s.frames[0].current_mesh->positions;
  double d02 = 0, d04 = 0;
  const auto& p2 = s.frames[2].current_mesh->positions;
  const auto& p4 = s.frames[4].current_mesh->positions;
  REQUIRE(p2.size() > 0);
  for (const Vec3& p : p2) {
    double a = 1e300, b = 1e300;
    for (const Vec3& q : p0) a = std::min(a, (p - q).squaredNorm());
    for (const Vec3& q : p4) b = std::min(b, (p - q).squaredNorm());
    d02 = std::max(d02, std::sqrt(a));
    d04 = std::max(d04, std::sqrt(b));
  }
  CHECK(d02 > 0);
  CHECK(d04 > 0);
  CHECK(s.frames[4].operations.size() == before.frames[1].operations.size());
  // Drawn light purple, unlike the keyframe.
  const Image mid = load_png(dir + "/mid.png"), key = load_png(dir + "/key0.png");
  int pm = 0, pk = 0;
  for (int y = 0; y < mid.h; ++y)
    for (int x = 0; x < mid.w; ++x) {
      pm += purple(mid.at(x, y));
      pk += purple(key.at(x, y));
    }
  CHECK(pm > mid.w * mid.h / 50);
  CHECK(pk < pm / 20);
}

TEST_CASE("the within-frame hint continues a row of strokes in yellow and A accepts it", "[within]") {
  const std::string dir = viewer_test::scratch_dir("within");
  const std::string session = copy_demo(dir);
  // Four short strokes in a row around the sphere (equal steps in longitude,
  // on the side the camera sees): a pattern to continue.
  const double step = 0.15, phi0 = -0.45;
  auto on_sphere = [](double phi, double z) {
    const double r = std::sqrt(1 - z * z);
    return std::to_string(r * std::cos(phi)) + " " + std::to_string(r * std::sin(phi)) + " " + std::to_string(z);
  };
  std::string row;
  for (int k = 0; k < 4; ++k) {
    const double phi = phi0 + step * k;
    row += "stroke world " + on_sphere(phi, 0.25) + ", " + on_sphere(phi, 0.15) + ", " + on_sphere(phi, 0.05) + "\n";
  }
  write_text(dir + "/w.script", "tool within\nframe 0\nbrush draw\nradius 0.02\n" + row + "wait_hints\ndump_hints " + dir +
                                    "/hints.json\nscreenshot " + dir + "/hints.png\ntool none\nscreenshot " + dir +
                                    "/none.png\ntool within\nwait_hints\nkey a\nsave\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/w.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const json hints = read_json(dir + "/hints.json");
  INFO(hints["suggestion_status"]);
  REQUIRE(hints["hints"].size() >= 1);
  int visible = 0;
  const double shown = fraction_at_hints(load_png(dir + "/hints.png"), hints, yellow, &visible);
  const double none = fraction_at_hints(load_png(dir + "/none.png"), hints, yellow);
  REQUIRE(visible >= 2);
  CHECK(shown > 0.8);
  CHECK(none < 0.05);
  // The hint continues the row: about one step further in longitude.
  Vec3 mean = Vec3::Zero();
  for (const auto& s : hints["hints"][0]["samples"])
    mean += Vec3(s["world"][0].get<double>(), s["world"][1].get<double>(), s["world"][2].get<double>());
  const double phi = std::atan2(mean.y(), mean.x());
  CHECK(std::abs(phi - (phi0 + 4 * step)) < 0.5 * step);
  // A accepted it: frame 0 has the demo's strokes, the row, and hinted strokes.
  const Session before = read_session(kDemo), s = read_session(session);
  const auto strokes = s.frames[0].strokes();
  REQUIRE(strokes.size() == before.frames[0].strokes().size() + 4 + hints["hints"].size());
  CHECK(strokes.back()->origin == StrokeOrigin::Hint);
  CHECK(strokes[strokes.size() - hints["hints"].size() - 1]->origin == StrokeOrigin::Manual);
}

TEST_CASE("edit propagation carries the previous frame's strokes onto a frame that does not copy it", "[propagation]") {
  const std::string dir = viewer_test::scratch_dir("propagation");
  const std::string session = copy_demo(dir);  // frames 0 (base, 6 strokes) and 4 (a copy of 0)
  write_text(dir + "/p.script", "tool propagation\nframe 4\nwait_hints\ndump_hints " + dir + "/copy.json\n"
                                    "add_frame base 8\nframe 8\nwait_hints\ndump_hints " + dir + "/base.json\nscreenshot " +
                                    dir + "/shown.png\nkey a\nsave\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/p.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  // Frame 4 copies frame 0: nothing to propagate, and the panel says why.
  const json copy = read_json(dir + "/copy.json");
  CHECK(copy["hints"].empty());
  CHECK(copy["suggestion_status"].get<std::string>().find("copies frame 0") != std::string::npos);
  // Frame 8 starts afresh: frame 4's strokes are suggested in yellow and A applies them with origin propagation.
  const json base = read_json(dir + "/base.json");
  INFO(base["suggestion_status"]);
  REQUIRE(base["hints"].size() >= 1);
  int visible = 0;
  CHECK(fraction_at_hints(load_png(dir + "/shown.png"), base, yellow, &visible) > 0.8);
  const Session s = read_session(session);
  REQUIRE(s.frames.size() == 3);
  const auto strokes = s.frames[2].strokes();
  REQUIRE(strokes.size() == base["hints"].size());
  for (const Stroke* st : strokes) CHECK(st->origin == StrokeOrigin::Propagation);
}

TEST_CASE("scale-free: a scene 1000 times larger looks the same and gets strokes 1000 times larger", "[scale]") {
  const std::string dir = viewer_test::scratch_dir("scale");
  std::string err;
  std::vector<double> radius;
  std::vector<Image> pictures;
  for (double scale : {1.0, 1000.0}) {
    // A lumpy sphere (not symmetric, so the picture depends on the camera).
    std::ostringstream obj;
    const int n = 24;
    obj.precision(17);
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j < n; ++j) {
        const double th = 3.14159265358979 * i / n, ph = 2 * 3.14159265358979 * j / n;
        const double r = scale * (1.0 + 0.15 * std::sin(3 * ph) * std::sin(th));
        obj << "v " << r * std::sin(th) * std::cos(ph) << " " << 0.7 * r * std::sin(th) * std::sin(ph) << " "
            << r * std::cos(th) << "\n";
      }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int a = i * n + j + 1, b = (i + 1) * n + j + 1, c = (i + 1) * n + (j + 1) % n + 1, d = i * n + (j + 1) % n + 1;
        obj << "f " << a << " " << b << " " << c << "\nf " << a << " " << c << " " << d << "\n";
      }
    const std::string tag = scale == 1.0 ? "small" : "large";
    write_text(dir + "/" + tag + ".obj", obj.str());
    const std::string session = write_text(dir + "/" + tag + ".autosculpt.json",
        R"({"format": "autosculpt.session", "version": 1, "meshes": {"body": {"uri": ")" + tag +
        R"(.obj"}}, "base": "body", "frames": [{"index": 0, "start": "base", "operations": []}]})");
    write_text(dir + "/" + tag + ".script", "tool none\nscreenshot " + dir + "/" + tag + ".png\n"
               "brush draw\nradius 0.05\nstroke screen 180 150, 200 150, 220 150\nsave\n");
    REQUIRE(run_viewer({session, "--script", dir + "/" + tag + ".script", "--size", "400x300", "--hide-ui"}, &err,
                       dir) == 0);
    INFO(err);
    const Session s = read_session(session);
    REQUIRE(s.frames[0].strokes().size() == 1);
    radius.push_back(s.frames[0].strokes()[0]->radius);
    pictures.push_back(load_png(dir + "/" + tag + ".png"));
  }
  CHECK(radius[1] / radius[0] == Approx(1000.0).epsilon(1e-6));
  int differ = 0, shape = 0;
  for (int y = 0; y < pictures[0].h; ++y)
    for (int x = 0; x < pictures[0].w; ++x) {
      const unsigned char *a = pictures[0].at(x, y), *b = pictures[1].at(x, y);
      shape += !background(a);
      bool d = false;
      for (int k = 0; k < 3; ++k) d |= std::abs(a[k] - b[k]) > 8;
      differ += d;
    }
  CHECK(shape > 5000);
  CHECK(differ < 0.01 * shape);
}

TEST_CASE("onion skin shows the previous frame in grey when enabled", "[onion]") {
  const std::string dir = viewer_test::scratch_dir("onion");
  // Frame 4 is frame 0 moved to the right: its onion skin is where frame 0 was.
  const std::string session = write_text(dir + "/moved.autosculpt.json", R"({
  "format": "autosculpt.session", "version": 1,
  "frames": [
    {"index": 0, "start": "base", "operations": []},
    {"index": 4, "start": {"copy": 0}, "operations": [
      {"type": "manipulation", "id": 1, "op": "translate", "translation": [0, 1.5, 0]}]},
    {"index": 8, "start": {"copy": 4}, "operations": [
      {"type": "stroke", "id": 2, "brush": "smooth", "mode": "surface", "radius": 0.05, "origin": "interpolation",
       "samples": [{"p": [1, 1.5, 0], "n": [1, 0, 0]}, {"p": [0.995, 1.5, 0.1], "n": [1, 0, 0]}]}]}
  ]})");
  write_text(dir + "/onion.script",
             "tool none\n"
             "frame 4\n"
             "camera zoom -3\n"
             "screenshot " + dir + "/off.png\n"
             "onion on\n"
             "screenshot " + dir + "/on.png\n"
             "onion off\n"
             "screenshot " + dir + "/off-again.png\n"
             "frame 8\n"
             "screenshot " + dir + "/interpolated.png\n"
             "fps 10\nplay on\n"
             "dump_hints " + dir + "/play-0.json\nsleep 200\n"
             "dump_hints " + dir + "/play-1.json\nsleep 200\n"
             "dump_hints " + dir + "/play-2.json\nsleep 200\n"
             "dump_hints " + dir + "/play-3.json\nsleep 200\n"
             "dump_hints " + dir + "/play-4.json\nplay off\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/onion.script", "--size", "400x300", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const Image off = load_png(dir + "/off.png"), on = load_png(dir + "/on.png"), again = load_png(dir + "/off-again.png");
  int ghost = 0, changed_back = 0;
  for (int y = 0; y < off.h; ++y)
    for (int x = 0; x < off.w; ++x) {
      if (background(off.at(x, y)) && greyish(on.at(x, y))) ++ghost;
      for (int k = 0; k < 3; ++k) changed_back += off.at(x, y)[k] != again.at(x, y)[k];
    }
  INFO("ghost pixels " << ghost);
  CHECK(ghost > 2000);
  CHECK(changed_back == 0);  // the toggle turns it off again
  // A frame made by interpolation (all its operations have that origin) is light purple.
  const Image interp = load_png(dir + "/interpolated.png");
  auto purple_share = [](const Image& im) {
    int shape = 0, purple = 0;
    for (int y = 0; y < im.h; ++y)
      for (int x = 0; x < im.w; ++x) {
        const unsigned char* p = im.at(x, y);
        if (background(p)) continue;
        ++shape;
        purple += p[2] > p[1] + 15 && p[0] > p[1] + 5;
      }
    return shape ? static_cast<double>(purple) / shape : 0.0;
  };
  CHECK(purple_share(interp) > 0.8);
  CHECK(purple_share(off) < 0.05);
  // Playing at 10 fps over timeline 0..8 shows more than one keyframe within a second.
  std::set<int> shown;
  for (int i = 0; i < 5; ++i) shown.insert(read_json(dir + "/play-" + std::to_string(i) + ".json")["frame"].get<int>());
  CHECK(shown.size() >= 2);
}

TEST_CASE("recorded pen events give the stroke its pressure and the mouse gives 1", "[tablet]") {
  const std::string dir = viewer_test::scratch_dir("tablet");
  const std::string session = copy_demo(dir);
  write_text(dir + "/pen.script",
             "tool none\n"
             "brush draw\n"
             "pen_axis 0 2048\n"
             "pen down 200 150 512\n"
             "pen move 210 152 1024\n"
             "pen move 220 154 1536\n"
             "pen move 230 156 2048\n"
             "pen up 230 156\n"
             "stroke screen 200 170, 210 172, 220 174\n"
             "save " + dir + "/out.autosculpt.json\n"
             "symmetry y\n"
             "stroke screen 200 140, 210 142, 220 144\n"
             "save " + dir + "/mirrored.autosculpt.json\n"
             "undo\n"
             "save " + dir + "/mirror-undone.autosculpt.json\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/pen.script", "--size", "400x300", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const Session out = read_session(dir + "/out.autosculpt.json");
  const auto strokes = out.frames.back().strokes();
  REQUIRE(strokes.size() == 5);
  const Stroke& pen = *strokes[3];
  REQUIRE(pen.samples.size() >= 3);
  CHECK(pen.samples.front().pressure == Approx(0.25));
  CHECK(pen.samples.back().pressure == Approx(1.0));
  for (std::size_t i = 1; i < pen.samples.size(); ++i) CHECK(pen.samples[i].pressure >= pen.samples[i - 1].pressure);
  for (const Sample& s : strokes[4]->samples) CHECK(s.pressure == 1.0);
  // With Y symmetry a stroke is recorded with its mirror image, and one undo takes both.
  const Session mirrored_session = read_session(dir + "/mirrored.autosculpt.json");
  const auto mirrored = mirrored_session.frames.back().strokes();
  REQUIRE(mirrored.size() == 7);
  const Stroke &a = *mirrored[5], &b = *mirrored[6];
  REQUIRE(a.samples.size() == b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    CHECK(b.samples[i].p.y() == -a.samples[i].p.y());
    CHECK(b.samples[i].p.x() == a.samples[i].p.x());
  }
  CHECK(read_session(dir + "/mirror-undone.autosculpt.json").frames.back().strokes().size() == 5);
}

TEST_CASE("the interactive viewer takes real X input: a mouse drag sculpts, A accepts the hints", "[gui]") {
  REQUIRE(std::system("command -v xdotool >/dev/null") == 0);  // scripts/install-deps.sh installs it
  const std::string dir = viewer_test::scratch_dir("gui");
  const std::string session = copy_demo(dir);
  const std::string journal = editing::journal_path(session);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (!freopen((dir + "/gui-stderr.txt").c_str(), "w", stderr)) _exit(127);
    execl(AUTOSCULPT_VIEWER, AUTOSCULPT_VIEWER, session.c_str(), "--size", "800x600", "--autosave", "0",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  auto sh = [&](const std::string& cmd) { return std::system(cmd.c_str()); };
  auto records = [&]() -> std::vector<editing::JournalRecord> {
    try {
      auto j = editing::read_journal(journal);
      return j ? j->records : std::vector<editing::JournalRecord>{};
    } catch (...) {
      return {};
    }
  };
  auto wait_for = [&](std::size_t n) {
    for (int i = 0; i < 500 && records().size() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return records().size();
  };
  const std::string wid = dir + "/window.txt";
  const bool found = sh("timeout 20 xdotool search --sync --name 'autosculpt viewer' | head -1 > '" + wid + "'") == 0;
  std::string w;
  std::ifstream(wid) >> w;
  if (!found || w.empty()) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    FAIL("the viewer's window did not appear");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // hints computed meanwhile
  // A drag over the shape (the canvas is right of the tools panel, above the timeline).
  sh("xdotool windowfocus --sync " + w + " mousemove --window " + w + " 530 230");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  sh("xdotool mousedown 1");
  for (int x = 540; x <= 600; x += 10) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    sh("xdotool mousemove --window " + w + " " + std::to_string(x) + " 236");
  }
  sh("xdotool mouseup 1");
  const std::size_t after_drag = wait_for(1);
  // A accepts the hints once the worker has recomputed them after the stroke
  // (before that there is nothing to accept and A does nothing): press until it takes.
  std::size_t after_a = after_drag;
  for (int attempt = 0; attempt < 12 && after_a == after_drag; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    sh("xdotool key --window " + w + " a");
    for (int i = 0; i < 50 && (after_a = records().size()) == after_drag; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  after_a = records().size();
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const auto r = records();
  REQUIRE(after_drag == 1);
  REQUIRE(r.size() == after_a);
  REQUIRE(r.size() >= 2);
  const Stroke& manual = std::get<Stroke>(*r[0].op);
  CHECK(manual.origin == StrokeOrigin::Manual);
  CHECK(manual.brush == BrushType::Clay);
  CHECK(manual.samples.size() >= 3);
  for (std::size_t i = 1; i < r.size(); ++i) CHECK(std::visit([](const auto& o) { return o.origin; }, *r[i].op) == StrokeOrigin::Hint);
}

TEST_CASE("the interactive viewer offers recovery of an unfinished session; Enter recovers", "[gui]") {
  REQUIRE(std::system("command -v xdotool >/dev/null") == 0);
  const std::string dir = viewer_test::scratch_dir("gui-recover");
  const std::string session = copy_demo(dir);
  // An unfinished session: two strokes journalled, then the script fails.
  write_text(dir + "/two.script", "tool none\nstroke screen 180 150, 200 150, 220 150\n"
                                  "stroke screen 180 170, 200 170, 220 170\nframe 99\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/two.script", "--size", "400x300", "--hide-ui"}, &err, dir) == 2);
  REQUIRE(editing::read_journal(editing::journal_path(session))->records.size() == 2);
  const std::string log = dir + "/gui-stderr.txt";
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (!freopen(log.c_str(), "w", stderr)) _exit(127);
    execl(AUTOSCULPT_VIEWER, AUTOSCULPT_VIEWER, session.c_str(), "--size", "800x600", static_cast<char*>(nullptr));
    _exit(127);
  }
  const std::string wid = dir + "/window.txt";
  const bool found =
      std::system(("timeout 20 xdotool search --sync --name 'autosculpt viewer' | head -1 > '" + wid + "'").c_str()) == 0;
  std::string w;
  std::ifstream(wid) >> w;
  auto stderr_text = [&] {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  bool recovered = false;
  for (int attempt = 0; found && !w.empty() && attempt < 10 && !recovered; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    // Held for a few frames: ImGui 1.86 reads the key state once per frame.
    std::system(("xdotool windowfocus --sync " + w + " keydown --window " + w + " Return sleep 0.15 keyup --window " + w +
                 " Return").c_str());
    for (int i = 0; i < 25 && !recovered; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      recovered = stderr_text().find("recovered 2 operations") != std::string::npos;
    }
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  INFO(stderr_text());
  CHECK(recovered);
  // The journal is kept (now continued by the recovered session), still with both strokes.
  CHECK(editing::read_journal(editing::journal_path(session))->records.size() == 2);
}

TEST_CASE("bad input: clear error, exit 2, nothing lost", "[bad_input]") {
  const std::string dir = viewer_test::scratch_dir("bad_input");
  std::string err;
  CHECK(run_viewer({dir + "/missing.autosculpt.json", "--screenshot", dir + "/x.png"}, &err, dir) == 2);
  CHECK(err.find("missing.autosculpt.json") != std::string::npos);
  const std::string broken = write_text(dir + "/broken.autosculpt.json", "{\"format\": \"autosculpt.session\", ");
  CHECK(run_viewer({broken, "--screenshot", dir + "/x.png"}, &err, dir) == 2);
  CHECK(err.find("broken.autosculpt.json") != std::string::npos);
  const std::string session = copy_demo(dir);
  write_text(dir + "/bad.script", "brush clay\nstroke screen 1 2\n");
  CHECK(run_viewer({session, "--script", dir + "/bad.script"}, &err, dir) == 2);
  CHECK(err.find("bad.script:2:") != std::string::npos);
  CHECK(run_viewer({session, "--frames", "zero"}, &err, dir) == 2);
  {  // No display at all: a clear message, exit 2.
    const std::string cmd = std::string("env -u DISPLAY '") + AUTOSCULPT_VIEWER + "' '" + session + "' --screenshot '" +
                            dir + "/x.png' 2>'" + dir + "/nodisplay.txt'";
    const int status = std::system(cmd.c_str());
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 2);
    std::ifstream in(dir + "/nodisplay.txt");
    std::stringstream ss;
    ss << in.rdbuf();
    CHECK(ss.str().find("xvfb-run") != std::string::npos);
  }
  CHECK(std::system(("test ! -e '" + dir + "/x.png'").c_str()) == 0);
  // An action that fails mid-script: exit 2 naming the line; the strokes before it are in the journal.
  write_text(dir + "/fails.script", "tool none\nstroke screen 180 150, 200 150, 220 150\nframe 99\n");
  CHECK(run_viewer({session, "--script", dir + "/fails.script", "--size", "400x300", "--hide-ui"}, &err, dir) == 2);
  CHECK(err.find("fails.script:3:") != std::string::npos);
  const auto j = editing::read_journal(editing::journal_path(session));
  REQUIRE(j);
  CHECK(j->records.size() == 1);
  // The next headless start refuses to run over an unrecovered journal.
  CHECK(run_viewer({session, "--screenshot", dir + "/y.png"}, &err, dir) == 2);
  CHECK(err.find("--recover") != std::string::npos);
  CHECK(editing::read_journal(editing::journal_path(session))->records.size() == 1);
}

TEST_CASE("kill -9 mid-script: recovery restores every completed stroke", "[recovery]") {
  // Without autosave (all in the journal), and with autosaves that restart the
  // journal on the autosave every few strokes.
  const bool autosave = GENERATE(false, true);
  const std::string dir = viewer_test::scratch_dir(autosave ? "recovery-autosave" : "recovery");
  const std::string session = copy_demo(dir);
  std::string script = "tool none\nbrush clay\nradius 0.04\n";
  for (int i = 0; i < 12; ++i) {
    const int y = 104 + 8 * i;
    script += "stroke screen 170 " + std::to_string(y) + ", 190 " + std::to_string(y + 2) + ", 210 " +
              std::to_string(y + 4) + ", 230 " + std::to_string(y + 6) + "\nsleep 150\n";
  }
  write_text(dir + "/long.script", script);
  const std::string journal = editing::journal_path(session);

  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string log = dir + "/killed-stderr.txt";
    if (!freopen(log.c_str(), "w", stderr)) _exit(127);
    execl(AUTOSCULPT_VIEWER, AUTOSCULPT_VIEWER, session.c_str(), "--script", (dir + "/long.script").c_str(), "--size",
          "400x300", "--hide-ui", "--autosave", autosave ? "0.25" : "0", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Completed strokes on disk: those in the journal's base file beyond the
  // original session's, plus the journal's records.
  const std::size_t original = read_session(kDemo).frames.back().strokes().size();
  auto completed_on_disk = [&]() -> std::size_t {
    try {
      const auto j = editing::read_journal(journal);
      if (!j) return 0;
      std::size_t n = j->records.size();
      if (j->base != "session")
        n += read_session(editing::base_path(session, j->base)).frames.back().strokes().size() - original;
      return n;
    } catch (...) {
      return 0;  // caught between two atomic renames: look again
    }
  };
  // Wait for a few completed strokes, then kill without warning.
  std::size_t seen = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    seen = std::max(seen, completed_on_disk());
    if (seen >= 5) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(seen >= 5);
  const auto j = editing::read_journal(journal);
  REQUIRE(j);
  CHECK((j->base != "session") == autosave);
  const std::size_t completed = completed_on_disk();
  CHECK(completed >= seen);
  CHECK(completed < 12);  // killed mid-script

  // Recover and save.
  write_text(dir + "/save.script", "tool none\nsave\n");
  std::string err;
  REQUIRE(run_viewer({session, "--recover", "--script", dir + "/save.script", "--size", "400x300", "--hide-ui"}, &err,
                     dir) == 0);
  INFO(err);
  CHECK(err.find("recovered " + std::to_string(j->records.size()) + " operations") != std::string::npos);
  const Session rec = read_session(session);
  const Session orig = read_session(kDemo);
  const auto before = orig.frames.back().strokes();
  const auto after = rec.frames.back().strokes();
  REQUIRE(after.size() == before.size() + completed);
  // The journal's strokes are the last ones, sample for sample.
  const std::size_t from_journal = j->records.size();
  for (std::size_t i = 0; i < from_journal; ++i) {
    const Stroke& want = std::get<Stroke>(*j->records[i].op);
    const Stroke& got = *after[after.size() - from_journal + i];
    CHECK(got.id == want.id);
    REQUIRE(got.samples.size() == want.samples.size());
    for (std::size_t k = 0; k < got.samples.size(); ++k) CHECK(got.samples[k].p == want.samples[k].p);
  }
  // And they are the strokes an uninterrupted run makes: run the whole script on a fresh copy.
  const std::string dir2 = viewer_test::scratch_dir(autosave ? "recovery-full-autosave" : "recovery-full");
  const std::string session2 = copy_demo(dir2);
  std::string full = script + "save " + dir2 + "/full.autosculpt.json\n";
  for (std::size_t p = full.find("sleep 150\n"); p != std::string::npos; p = full.find("sleep 150\n")) full.erase(p, 10);
  write_text(dir2 + "/full.script", full);
  REQUIRE(run_viewer({session2, "--script", dir2 + "/full.script", "--size", "400x300", "--hide-ui"}, &err, dir2) == 0);
  const Session whole = read_session(dir2 + "/full.autosculpt.json");
  const auto all = whole.frames.back().strokes();
  REQUIRE(all.size() >= before.size() + completed);
  for (std::size_t i = 0; i < completed; ++i) {
    const Stroke& a = *all[before.size() + i];
    const Stroke& b = *after[before.size() + i];
    REQUIRE(a.samples.size() == b.samples.size());
    for (std::size_t k = 0; k < a.samples.size(); ++k) CHECK(a.samples[k].p == b.samples[k].p);
  }
  // Saving removed the journal and the autosave: nothing left to recover.
  CHECK_FALSE(editing::read_journal(journal));
  CHECK(std::system(("ls '" + dir + "' | grep -q autosave-").c_str()) != 0);
}

namespace {

bool green(const unsigned char* p) { return p[1] > 110 && p[1] > p[0] + 40 && p[1] > p[2] + 40; }
bool red(const unsigned char* p) { return p[0] > 130 && p[0] > p[1] + 60 && p[0] > p[2] + 60; }

// A point of the unit sphere (the demo's base) at longitude phi and height z, as script text.
std::string on_sphere(double phi, double z) {
  const double r = std::sqrt(1 - z * z);
  return std::to_string(r * std::cos(phi)) + " " + std::to_string(r * std::sin(phi)) + " " + std::to_string(z);
}

// A polyline along a parallel of the sphere, as "X Y Z, X Y Z, ...".
std::string parallel(double phi0, double phi1, double z, int n = 8) {
  std::string s;
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + on_sphere(phi0 + (phi1 - phi0) * i / (n - 1), z);
  return s;
}

// Four short strokes across the parallel z = 0.45 on the side the camera faces
// (yaw 0.6, pitch 0.35: longitude 0.6, height 0.34), the clone's source strokes, as script lines.
std::string row_of_strokes() {
  std::string row;
  for (int k = 0; k < 4; ++k) {
    const double phi = 0.375 + 0.15 * k;
    row += "stroke world " + on_sphere(phi, 0.55) + ", " + on_sphere(phi, 0.45) + ", " + on_sphere(phi, 0.35) + "\n";
  }
  return row;
}

double distance_to_polyline(const Vec3& p, const std::vector<Vec3>& line) {
  double best = 1e300;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Vec3 a = line[i - 1], d = line[i] - a;
    const double t = std::clamp((p - a).dot(d) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (a + t * d - p).norm());
  }
  return best;
}

std::vector<Vec3> gesture_points(const json& dump, const char* which) {
  std::vector<Vec3> out;
  for (const auto& s : dump["clone_gestures"][which])
    out.emplace_back(s["world"][0].get<double>(), s["world"][1].get<double>(), s["world"][2].get<double>());
  return out;
}

// Fraction of the gesture's visible points whose pixel (or a neighbour within 2 pixels) passes `test`.
double fraction_at_gesture(const Image& im, const json& dump, const char* which, bool (*test)(const unsigned char*)) {
  json as_hints;
  as_hints["hints"] = json::array({json{{"samples", dump["clone_gestures"][which]}}});
  return fraction_at_hints(im, as_hints, test);
}

int count_origin(const Keyframe& f, StrokeOrigin o) {
  int n = 0;
  for (const Stroke* s : f.strokes()) n += s->origin == o;
  return n;
}

}  // namespace

TEST_CASE("workflow clone: a source gesture over a row of strokes and a target gesture clone the row there; A accepts in one undo step", "[clone]") {
  const std::string dir = viewer_test::scratch_dir("clone");
  const std::string session = copy_demo(dir);
  // A fresh frame 8 with a row of four strokes across the parallel z = 0.45;
  // the source gesture runs along that parallel, the target along z = -0.05.
  write_text(dir + "/c.script",
             "add_frame base 8\nframe 8\ntool none\nbrush draw\nradius 0.02\n" + row_of_strokes() +
                 "tool clone\n"
                 "gesture source world " + parallel(0.25, 0.95, 0.45) + "\n"
                 "wait_hints\ndump_hints " + dir + "/source.json\n"
                 "gesture target world " + parallel(0.25, 0.95, -0.05) + "\n"
                 "wait_hints\ndump_hints " + dir + "/hints.json\nscreenshot " + dir + "/shown.png\n"
                 "tool none\nscreenshot " + dir + "/none.png\ntool clone\nwait_hints\n"
                 "key a\nwait_hints\nsave " + dir + "/accepted.autosculpt.json\ndump_hints " + dir + "/after.json\n"
                 "key ctrl+z\nsave " + dir + "/undone.autosculpt.json\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/c.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  // The source gesture alone marks the four strokes and asks for a target.
  const json source = read_json(dir + "/source.json");
  INFO(source["suggestion_status"]);
  CHECK(source["clone_marked"].get<int>() == 4);
  CHECK(source["hints"].empty());
  CHECK(source["suggestion_status"].get<std::string>().find("target gesture") != std::string::npos);
  // With the target: four clones, near the target gesture and far from the source.
  const json hints = read_json(dir + "/hints.json");
  INFO(hints["suggestion_status"]);
  REQUIRE(hints["hints"].size() == 4);
  const std::vector<Vec3> src = gesture_points(hints, "source"), dst = gesture_points(hints, "target");
  REQUIRE(src.size() >= 2);
  REQUIRE(dst.size() >= 2);
  const double radius = 0.02 * 2 * std::sqrt(3.0);  // radius 0.02 of the unit sphere's box diagonal (about)
  double worst_target = 0, nearest_source = 1e300;
  Vec3 mean = Vec3::Zero();
  int n = 0;
  for (const auto& h : hints["hints"])
    for (const auto& s : h["samples"]) {
      const Vec3 p(s["world"][0].get<double>(), s["world"][1].get<double>(), s["world"][2].get<double>());
      worst_target = std::max(worst_target, distance_to_polyline(p, dst));
      nearest_source = std::min(nearest_source, distance_to_polyline(p, src));
      mean += p;
      ++n;
    }
  mean /= std::max(n, 1);
  INFO("clone samples: farthest from the target gesture " << worst_target / radius << " radii, nearest to the source "
                                                          << nearest_source / radius << " radii, mean z " << mean.z());
  CHECK(worst_target < 3 * radius);
  CHECK(nearest_source > 4 * radius);
  CHECK(std::abs(mean.z() - (-0.05)) < 1.5 * radius);
  // Drawn (the paper's Fig. 7): the clones' preview in yellow, the source gesture in red, the target in green;
  // none of it without the tool.
  const Image shown = load_png(dir + "/shown.png"), none = load_png(dir + "/none.png");
  int visible = 0;
  const double yellow_shown = fraction_at_hints(shown, hints, yellow, &visible);
  const double red_shown = fraction_at_gesture(shown, hints, "source", red);
  const double green_shown = fraction_at_gesture(shown, hints, "target", green);
  const double yellow_none = fraction_at_hints(none, hints, yellow), red_none = fraction_at_gesture(none, hints, "source", red),
               green_none = fraction_at_gesture(none, hints, "target", green);
  INFO("visible clone samples " << visible << ": yellow " << yellow_shown << " (without the tool " << yellow_none
                                << "); source gesture red " << red_shown << " (without " << red_none
                                << "); target gesture green " << green_shown << " (without " << green_none << ")");
  REQUIRE(visible >= 5);
  CHECK(yellow_shown > 0.8);
  CHECK(yellow_none < 0.05);
  CHECK(red_shown > 0.7);
  CHECK(red_none < 0.05);
  CHECK(green_shown > 0.7);
  CHECK(green_none < 0.05);
  // A: the clones are strokes of frame 8 with origin clone; the target is used up, the source stays.
  const Session accepted = read_session(dir + "/accepted.autosculpt.json");
  const int f8 = accepted.find_frame(8);
  REQUIRE(f8 >= 0);
  CHECK(accepted.frames[f8].strokes().size() == 8);
  CHECK(count_origin(accepted.frames[f8], StrokeOrigin::Clone) == 4);
  const json after = read_json(dir + "/after.json");
  CHECK(after["hints"].empty());
  CHECK(after["clone_gestures"].contains("source"));
  CHECK(!after["clone_gestures"].contains("target"));
  // One undo takes all four back.
  const Session undone = read_session(dir + "/undone.autosculpt.json");
  CHECK(undone.frames[undone.find_frame(8)].strokes().size() == 4);
  CHECK(count_origin(undone.frames[undone.find_frame(8)], StrokeOrigin::Clone) == 0);
}

TEST_CASE("workflow clone: a new target replaces the preview, the selection brush accepts part, bad gestures only say why", "[clone]") {
  const std::string dir = viewer_test::scratch_dir("clone-more");
  const std::string session = copy_demo(dir);
  write_text(dir + "/c.script",
             "add_frame base 8\nframe 8\ntool clone\nradius 0.02\n"
             // Bad input first: nothing under the source, a gesture off the surface, a click.
             "gesture source world " + parallel(0.25, 0.95, 0.45) + "\nwait_hints\ndump_hints " + dir + "/empty.json\n"
             "gesture clear\ngesture source world 0 0 100, 0 1 100\ndump_hints " + dir + "/off.json\n"
             "gesture source screen 5 5, 6 6\ndump_hints " + dir + "/offscreen.json\n"
             "gesture source screen 240 180, 240 180\ndump_hints " + dir + "/click.json\n"
             "gesture target world " + parallel(0.25, 0.95, -0.05) + "\nwait_hints\n"
             "tool none\nbrush draw\n" + row_of_strokes() + "tool clone\n"
             "gesture source world " + parallel(0.25, 0.95, 0.45) + "\n"
             "gesture target world " + parallel(0.25, 0.95, -0.05) + "\nwait_hints\ndump_hints " + dir + "/first.json\n"
             "gesture target world " + parallel(0.25, 0.95, 0.85) + "\nwait_hints\ndump_hints " + dir + "/second.json\n"
             "clone size scale\ngesture target world " + parallel(0.6, 0.95, 0.85) + "\nwait_hints\ndump_hints " + dir + "/scaled.json\n"
             "key escape\nwait_hints\ndump_hints " + dir + "/cleared.json\nsave\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/c.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const json empty = read_json(dir + "/empty.json");
  CHECK(empty["suggestion_status"].get<std::string>().find("no strokes under the source gesture") != std::string::npos);
  CHECK(read_json(dir + "/off.json")["status"].get<std::string>().find("off the surface") != std::string::npos);
  CHECK(read_json(dir + "/offscreen.json")["status"].get<std::string>().find("starts on the shape") != std::string::npos);
  CHECK(read_json(dir + "/offscreen.json")["clone_gestures"].empty());
  CHECK(read_json(dir + "/click.json")["status"].get<std::string>().find("too short") != std::string::npos);
  auto mean_z = [](const json& d) {
    double z = 0;
    int n = 0;
    for (const auto& h : d["hints"])
      for (const auto& s : h["samples"]) {
        z += s["world"][2].get<double>();
        ++n;
      }
    return n ? z / n : 0.0;
  };
  const json first = read_json(dir + "/first.json"), second = read_json(dir + "/second.json"),
             scaled = read_json(dir + "/scaled.json");
  INFO(first["suggestion_status"] << " / " << second["suggestion_status"] << " / " << scaled["suggestion_status"]);
  REQUIRE(first["hints"].size() == 4);
  REQUIRE(second["hints"].size() == 4);
  CHECK(mean_z(first) < 0.1);
  CHECK(mean_z(second) > 0.7);  // replaced, not added
  // Size scaled with the gesture's length: half as long a target, smaller clones.
  REQUIRE(scaled["hints"].size() == 4);
  auto extent = [](const json& d) {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const auto& h : d["hints"])
      for (const auto& s : h["samples"]) {
        const Vec3 p(s["world"][0].get<double>(), s["world"][1].get<double>(), s["world"][2].get<double>());
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    return (hi - lo).norm();
  };
  CHECK(extent(scaled) < 0.75 * extent(second));
  const json cleared = read_json(dir + "/cleared.json");
  CHECK(cleared["hints"].empty());
  CHECK(cleared["clone_gestures"].empty());
  // The selection brush accepts part: along the first clone only (where it is on screen when frame 8 is the last frame).
  const std::string gestures = "frame 8\ntool clone\nradius 0.02\ngesture source world " + parallel(0.25, 0.95, 0.45) +
                               "\ngesture target world " + parallel(0.25, 0.95, -0.05) + "\nwait_hints\n";
  write_text(dir + "/look.script", gestures + "dump_hints " + dir + "/look.json\n");
  REQUIRE(run_viewer({session, "--script", dir + "/look.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  const json look = read_json(dir + "/look.json");
  REQUIRE(look["hints"].size() == 4);
  std::string path;
  for (const auto& s : look["hints"][0]["samples"])
    if (s["visible"].get<bool>())
      path += (path.empty() ? "" : ", ") + std::to_string(s["screen"][0].get<double>()) + " " +
              std::to_string(s["screen"][1].get<double>());
  REQUIRE(path.find(',') != std::string::npos);
  write_text(dir + "/s.script", gestures + "brush select\nradius 0.005\nstroke screen " + path + "\nsave\n");
  const std::string saved = dir + "/demo.autosculpt.json";
  REQUIRE(run_viewer({session, "--script", dir + "/s.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  const Session s = read_session(saved);
  const int cloned = count_origin(s.frames[s.find_frame(8)], StrokeOrigin::Clone);
  CHECK(cloned >= 1);
  CHECK(cloned < 4);
  // Plain mouse drags (the window system's path) with the clone tool: the first
  // is the source, drawn red while it is made; the second the target.
  auto drag = [&](const char* which, bool screenshot_midway) {
    std::string out;
    const auto& pts = look["clone_gestures"][which];
    for (std::size_t i = 0; i < pts.size(); ++i) {
      out += std::string(i == 0 ? "mouse down " : "mouse move ") + std::to_string(pts[i]["screen"][0].get<double>()) + " " +
             std::to_string(pts[i]["screen"][1].get<double>()) + "\n";
      if (screenshot_midway && i + 1 == pts.size()) out += "screenshot " + dir + "/midway.png\n";
    }
    const auto& last = pts[pts.size() - 1];
    return out + "mouse up " + std::to_string(last["screen"][0].get<double>()) + " " +
           std::to_string(last["screen"][1].get<double>()) + "\n";
  };
  write_text(dir + "/m.script", "frame 8\ntool clone\nradius 0.02\n" + drag("source", true) + "wait_hints\ndump_hints " + dir +
                                    "/mouse-source.json\n" + drag("target", false) + "wait_hints\ndump_hints " + dir +
                                    "/mouse.json\n");
  REQUIRE(run_viewer({session, "--script", dir + "/m.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const json ms = read_json(dir + "/mouse-source.json"), mt = read_json(dir + "/mouse.json");
  INFO(ms["suggestion_status"] << " / " << mt["suggestion_status"]);
  CHECK(fraction_at_gesture(load_png(dir + "/midway.png"), look, "source", red) > 0.7);  // drawn as it is made
  CHECK(ms["clone_marked"].get<int>() >= 3);
  CHECK(ms["clone_gestures"].contains("source"));
  CHECK(!ms["clone_gestures"].contains("target"));
  CHECK(mt["clone_gestures"].contains("target"));
  CHECK(mt["hints"].size() == ms["clone_marked"].get<std::size_t>());
  CHECK(mean_z(mt) < 0.1);
}

TEST_CASE("edit propagation push: the frame's new strokes go to two other frames, and one undo takes both back", "[push]") {
  const std::string dir = viewer_test::scratch_dir("push");
  const std::string session = copy_demo(dir);  // frames 0 (base) and 4 (a copy of 0, 3 strokes)
  auto f = [](const std::string& path, int index, StrokeOrigin o) {
    const Session s = read_session(path);
    return count_origin(s.frames[static_cast<std::size_t>(s.find_frame(index))], o);
  };
  write_text(dir + "/p.script",
             "add_frame base 8\nadd_frame base 12\nframe 4\ntool propagation\n"
             "propagate push\nwait_hints\ndump_hints " + dir + "/no-targets.json\n"
             "propagate push 0\nwait_hints\ndump_hints " + dir + "/copied.json\n"
             "propagate push 8 12\npropagate last 2\nbrush draw\nradius 0.02\n"
             "stroke world " + on_sphere(-0.3, 0.5) + ", " + on_sphere(-0.1, 0.5) + ", " + on_sphere(0.1, 0.5) + "\n"
             "stroke world " + on_sphere(-0.3, -0.5) + ", " + on_sphere(-0.1, -0.5) + ", " + on_sphere(0.1, -0.5) + "\n"
             "wait_hints\ndump_hints " + dir + "/push.json\n"
             "key a\nsave " + dir + "/pushed.autosculpt.json\n"
             "key ctrl+z\nsave " + dir + "/undone.autosculpt.json\n"
             "key ctrl+shift+z\nsave " + dir + "/redone.autosculpt.json\n"
             "frame 12\nkey ctrl+z\nsave " + dir + "/undone-there.autosculpt.json\n"
             // Redone, then frame 8 gets a stroke of its own: undo of the push on frame 4 is refused (it
             // would take frame 8's newer stroke instead) until that stroke is undone there.
             "key ctrl+shift+z\nframe 8\nstroke world " + on_sphere(0.6, 0.2) + ", " + on_sphere(0.7, 0.2) + "\n"
             "frame 4\nkey ctrl+z\ndump_hints " + dir + "/refused.json\nsave " + dir + "/refused.autosculpt.json\n"
             "frame 8\nkey ctrl+z\nframe 4\nkey ctrl+z\nsave " + dir + "/finally.autosculpt.json\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/p.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  CHECK(read_json(dir + "/no-targets.json")["suggestion_status"].get<std::string>().find("tick the frames") != std::string::npos);
  const json copied = read_json(dir + "/copied.json");
  CHECK(copied["push"].empty());
  CHECK(copied["suggestion_status"].get<std::string>().find("copies or is copied") != std::string::npos);
  const json push = read_json(dir + "/push.json");
  INFO(push["suggestion_status"]);
  REQUIRE(push["push"].size() == 2);
  CHECK(push["push"][0]["frame"] == 8);
  CHECK(push["push"][0]["strokes"] == 2);
  CHECK(push["push"][1]["frame"] == 12);
  CHECK(push["push"][1]["strokes"] == 2);
  const std::string pushed = dir + "/pushed.autosculpt.json";
  CHECK(f(pushed, 8, StrokeOrigin::Propagation) == 2);
  CHECK(f(pushed, 12, StrokeOrigin::Propagation) == 2);
  CHECK(f(pushed, 4, StrokeOrigin::Manual) == static_cast<int>(read_session(kDemo).frames[1].strokes().size()) + 2);
  CHECK(read_session(pushed).frames[static_cast<std::size_t>(read_session(pushed).find_frame(8))].strokes().size() == 2);
  // One undo on frame 4 removes the push from both frames; redo brings both back; undo on frame 12 takes the whole push.
  CHECK(f(dir + "/undone.autosculpt.json", 8, StrokeOrigin::Propagation) == 0);
  CHECK(f(dir + "/undone.autosculpt.json", 12, StrokeOrigin::Propagation) == 0);
  CHECK(f(dir + "/undone.autosculpt.json", 4, StrokeOrigin::Manual) == f(pushed, 4, StrokeOrigin::Manual));  // its own strokes stay
  CHECK(f(dir + "/redone.autosculpt.json", 8, StrokeOrigin::Propagation) == 2);
  CHECK(f(dir + "/redone.autosculpt.json", 12, StrokeOrigin::Propagation) == 2);
  CHECK(f(dir + "/undone-there.autosculpt.json", 8, StrokeOrigin::Propagation) == 0);
  CHECK(f(dir + "/undone-there.autosculpt.json", 12, StrokeOrigin::Propagation) == 0);
  CHECK(read_json(dir + "/refused.json")["status"].get<std::string>().find("other changes since") != std::string::npos);
  CHECK(f(dir + "/refused.autosculpt.json", 8, StrokeOrigin::Propagation) == 2);
  CHECK(f(dir + "/refused.autosculpt.json", 8, StrokeOrigin::Manual) == 1);
  CHECK(f(dir + "/refused.autosculpt.json", 12, StrokeOrigin::Propagation) == 2);
  CHECK(f(dir + "/finally.autosculpt.json", 8, StrokeOrigin::Propagation) == 0);
  CHECK(f(dir + "/finally.autosculpt.json", 8, StrokeOrigin::Manual) == 0);
  CHECK(f(dir + "/finally.autosculpt.json", 12, StrokeOrigin::Propagation) == 0);
  // The journal saw every operation, undo and redo, each on its own frame: replaying it gives the last state.
  const auto j = editing::read_journal(editing::journal_path(session));
  REQUIRE(j);
  SculptDocument replayed(read_session(session));
  editing::replay_journal(replayed, *j);
  const Session last = read_session(dir + "/finally.autosculpt.json");
  for (int index : {4, 8, 12})
    CHECK(replayed.session().frames[static_cast<std::size_t>(replayed.session().find_frame(index))].strokes().size() ==
          last.frames[static_cast<std::size_t>(last.find_frame(index))].strokes().size());
}

TEST_CASE("edit propagation push within the frame: details beside one rib are suggested beside the similar ribs in yellow", "[push]") {
  const std::string dir = viewer_test::scratch_dir("push-within");
  const std::string session = copy_demo(dir);
  auto meridian = [](double phi, double z0, double z1, int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + on_sphere(phi, z0 + (z1 - z0) * i / (n - 1));
    return s;
  };
  // Three equal ribs (draw) on the side the camera faces, then two short clay details beside the first.
  std::string strokes = "brush draw\nradius 0.02\n";
  for (double phi : {0.2, 0.6, 1.0}) strokes += "stroke world " + meridian(phi, -0.6, 0.6, 9) + "\n";
  strokes += "brush clay\nradius 0.008\n";
  for (double z : {-0.35, 0.1}) strokes += "stroke world " + meridian(0.32, z, z + 0.12, 3) + "\n";
  write_text(dir + "/w.script", "add_frame base 8\nframe 8\ntool none\n" + strokes +
                                    "tool propagation\npropagate push within\nwait_hints\ndump_hints " + dir +
                                    "/hints.json\nscreenshot " + dir + "/shown.png\n"
                                    "key a\nsave " + dir + "/accepted.autosculpt.json\nkey ctrl+z\nsave " + dir +
                                    "/undone.autosculpt.json\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/w.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const json hints = read_json(dir + "/hints.json");
  INFO(hints["suggestion_status"]);
  REQUIRE(hints["hints"].size() == 4);  // two details beside each of the other two ribs
  REQUIRE(hints["push"].size() == 1);
  CHECK(hints["push"][0]["frame"] == 8);
  int visible = 0;
  CHECK(fraction_at_hints(load_png(dir + "/shown.png"), hints, yellow, &visible) > 0.8);
  CHECK(visible >= 4);
  // Beside the ribs at longitudes 0.6 and 1.0 (the details' offset 0.12 from theirs), two each.
  int beside[2] = {0, 0};
  for (const auto& h : hints["hints"]) {
    Vec3 m = Vec3::Zero();
    for (const auto& s : h["samples"]) m += Vec3(s["world"][0].get<double>(), s["world"][1].get<double>(), s["world"][2].get<double>());
    const double phi = std::atan2(m.y(), m.x());
    for (int k = 0; k < 2; ++k) beside[k] += std::abs(phi - (0.6 + 0.4 * k + 0.12)) < 0.08;
  }
  CHECK(beside[0] == 2);
  CHECK(beside[1] == 2);
  const Session accepted = read_session(dir + "/accepted.autosculpt.json"), undone = read_session(dir + "/undone.autosculpt.json");
  CHECK(count_origin(accepted.frames[accepted.find_frame(8)], StrokeOrigin::Propagation) == 4);
  CHECK(count_origin(undone.frames[undone.find_frame(8)], StrokeOrigin::Propagation) == 0);
  CHECK(undone.frames[undone.find_frame(8)].strokes().size() == 5);
}

TEST_CASE("workflow clone to another frame: the source drawn on one frame, the target on another (the paper's Fig. 7d)", "[clone]") {
  const std::string dir = viewer_test::scratch_dir("clone-frames");
  const std::string session = copy_demo(dir);
  write_text(dir + "/c.script",
             "add_frame base 8\nadd_frame base 12\nframe 8\ntool none\nbrush draw\nradius 0.02\n" + row_of_strokes() +
                 "tool clone\ngesture source world " + parallel(0.25, 0.95, 0.45) + "\n"
                 "frame 12\ngesture target world " + parallel(0.25, 0.95, -0.05) + "\n"
                 "wait_hints\ndump_hints " + dir + "/target.json\nkey a\nwait_hints\nframe 8\nwait_hints\ndump_hints " + dir +
                 "/source.json\nsave\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/c.script", "--size", "480x360", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  const json target = read_json(dir + "/target.json"), source = read_json(dir + "/source.json");
  INFO(target["suggestion_status"]);
  CHECK(target["frame"] == 12);
  CHECK(target["hints"].size() == 4);
  CHECK(target["clone_gestures"].contains("target"));
  CHECK(!target["clone_gestures"].contains("source"));  // drawn on frame 8, shown there
  CHECK(source["clone_gestures"].contains("source"));
  const Session s = read_session(session);
  CHECK(count_origin(s.frames[s.find_frame(12)], StrokeOrigin::Clone) == 4);
  CHECK(s.frames[s.find_frame(12)].strokes().size() == 4);
  CHECK(s.frames[s.find_frame(8)].strokes().size() == 4);
}

namespace {
// Mean of (blue - green) over the shape's pixels: the light purple of the in-betweens' ghosts raises it.
double purple_tint(const Image& im) {
  double sum = 0;
  int n = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) {
      const unsigned char* p = im.at(x, y);
      if (background(p)) continue;
      sum += static_cast<double>(p[2]) - p[1];
      ++n;
    }
  return n ? sum / n : 0.0;
}

// Runs `script` in the viewer on `session` in the background and kills it
// (SIGKILL) once `done(journal records)` holds; false when that never happened.
bool run_and_kill_when(const std::string& session, const std::string& script, const std::string& dir,
                       const std::function<bool(const std::vector<editing::JournalRecord>&)>& done) {
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    if (!freopen((dir + "/killed-stderr.txt").c_str(), "w", stderr)) _exit(127);
    execl(AUTOSCULPT_VIEWER, AUTOSCULPT_VIEWER, session.c_str(), "--script", script.c_str(), "--size", "320x240",
          "--hide-ui", "--autosave", "0", static_cast<char*>(nullptr));
    _exit(127);
  }
  bool ok = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (!ok && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    try {
      const auto j = editing::read_journal(editing::journal_path(session));
      ok = j && done(j->records);
    } catch (...) {
    }
    if (!ok) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return ok;
}
}  // namespace

TEST_CASE("in-betweens: light-purple ghosts before A, added as one undo step, redo and kill -9 recovery restore them",
          "[inbetweens]") {
  const std::string dir = viewer_test::scratch_dir("inbetweens");
  const std::string session = copy_demo(dir);  // frames 0 and 4
  write_text(dir + "/i.script", "tool none\nframe 0\nscreenshot " + dir + "/plain.png\n"
                                "tool interpolation\ninbetweens 3\nwait_hints\nscreenshot " + dir + "/preview.png\n"
                                "dump_hints " + dir + "/preview.json\n"
                                "key a\nsave " + dir + "/added.autosculpt.json\nscreenshot " + dir + "/added.png\n"
                                "key ctrl+z\nsave " + dir + "/undone.autosculpt.json\n"
                                "key ctrl+shift+z\nsave " + dir + "/redone.autosculpt.json\n"
                                "key ctrl+z\nkey ctrl+shift+z\nsave " + dir + "/again.autosculpt.json\n"
                                "frame 2\nkey ctrl+z\nsave " + dir + "/from-inbetween.autosculpt.json\n"
                                "key ctrl+shift+z\nsave " + dir + "/back.autosculpt.json\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/i.script", "--size", "320x240", "--hide-ui"}, &err, dir) == 0);
  INFO(err);
  // Before A: nothing added yet, the in-betweens are drawn over the frame as light-purple ghosts.
  const json preview = read_json(dir + "/preview.json");
  CHECK(preview["suggestion_status"].get<std::string>().find("3 in-betweens") != std::string::npos);
  const double plain = purple_tint(load_png(dir + "/plain.png")), ghosts = purple_tint(load_png(dir + "/preview.png")),
               added = purple_tint(load_png(dir + "/added.png"));
  INFO("blue - green: plain " << plain << ", with ghosts " << ghosts << ", after A " << added);
  CHECK(ghosts > plain + 6);
  CHECK(added < ghosts - 4);  // accepted: frame 0 is drawn as itself again, the ghosts are gone
  const Session original = read_session(kDemo);
  const Session a = read_session(dir + "/added.autosculpt.json");
  const Session u = read_session(dir + "/undone.autosculpt.json");
  const Session r = read_session(dir + "/redone.autosculpt.json");
  const Session again = read_session(dir + "/again.autosculpt.json");
  const Session back = read_session(dir + "/back.autosculpt.json");
  REQUIRE(a.frames.size() == 5);
  // Ctrl+Z on one of the in-betweens (no edits of its own) also undoes the whole group.
  CHECK(read_session(dir + "/from-inbetween.autosculpt.json").frames.size() == 2);
  // One undo step removes all three; redo restores them exactly.
  REQUIRE(u.frames.size() == 2);
  CHECK(u.frames[0].operations.size() == original.frames[0].operations.size());
  CHECK(u.frames[1].operations.size() == original.frames[1].operations.size());
  for (const Session* s : {&r, &again, &back}) {
    REQUIRE(s->frames.size() == 5);
    for (std::size_t k = 0; k < 5; ++k) {
      CHECK(s->frames[k].index == a.frames[k].index);
      CHECK(s->frames[k].operations.size() == a.frames[k].operations.size());
      REQUIRE(s->frames[k].current_mesh);
      CHECK(s->frames[k].current_mesh->positions == a.frames[k].current_mesh->positions);
    }
  }

  // kill -9 after the undo, and after the redo: recovery gives what the viewer showed.
  const bool after_redo = GENERATE(false, true);
  const std::string dir2 = viewer_test::scratch_dir(after_redo ? "inbetweens-kill-redo" : "inbetweens-kill-undo");
  const std::string session2 = copy_demo(dir2);
  write_text(dir2 + "/k.script", "tool interpolation\nframe 0\ninbetweens 3\nwait_hints\nkey a\nkey ctrl+z\n" +
                                     std::string(after_redo ? "key ctrl+shift+z\n" : "") + "sleep 60000\n");
  const bool killed = run_and_kill_when(session2, dir2 + "/k.script", dir2, [&](const auto& rec) {
    std::size_t remove_at = rec.size();
    for (std::size_t i = 0; i < rec.size(); ++i)
      if (rec[i].type == editing::JournalRecord::Type::RemoveFrames) remove_at = i;
    if (remove_at == rec.size()) return false;
    return after_redo ? rec.size() == 2 * remove_at + 1 : rec.size() == remove_at + 1;
  });
  REQUIRE(killed);
  write_text(dir2 + "/save.script", "tool none\nsave\n");
  REQUIRE(run_viewer({session2, "--recover", "--script", dir2 + "/save.script", "--size", "320x240", "--hide-ui"}, &err,
                     dir2) == 0);
  const Session rec = read_session(session2);
  REQUIRE(rec.frames.size() == (after_redo ? 5u : 2u));
  const Session& want = after_redo ? a : u;
  for (std::size_t k = 0; k < rec.frames.size(); ++k) {
    CHECK(rec.frames[k].index == want.frames[k].index);
    CHECK(rec.frames[k].operations.size() == want.frames[k].operations.size());
    CHECK(rec.frames[k].current_mesh->positions == want.frames[k].current_mesh->positions);
  }
}

TEST_CASE("the dynamic-topology detail is a real, scale-free setting: finer detail, denser strokes; kept next to the "
          "session and in the journal", "[dyntopo]") {
  // Triangles a stroke adds to a sphere of radius `scale`, with the detail the
  // settings file (or the script) gives.
  auto added = [&](const std::string& name, const std::string& settings, const std::string& pre, double scale,
                   json* after_dump) {
    const std::string dir = viewer_test::scratch_dir(name);
    std::ostringstream obj;
    const int n = 24;
    obj.precision(17);
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j < n; ++j) {
        const double th = 3.14159265358979 * i / n, ph = 2 * 3.14159265358979 * j / n;
        obj << "v " << scale * std::sin(th) * std::cos(ph) << " " << scale * std::sin(th) * std::sin(ph) << " "
            << scale * std::cos(th) << "\n";
      }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int a = i * n + j + 1, b = (i + 1) * n + j + 1, c = (i + 1) * n + (j + 1) % n + 1, d = i * n + (j + 1) % n + 1;
        obj << "f " << a << " " << b << " " << c << "\nf " << a << " " << c << " " << d << "\n";
      }
    write_text(dir + "/ball.obj", obj.str());
    const std::string session = write_text(dir + "/ball.autosculpt.json",
        R"({"format": "autosculpt.session", "version": 1, "meshes": {"body": {"uri": "ball.obj"}}, "base": "body",
            "frames": [{"index": 0, "start": "base", "operations": []}]})");
    if (!settings.empty()) write_text(session + ".viewer.json", settings);
    write_text(dir + "/d.script", "tool none\nbrush draw\nradius 0.05\n" + pre + "dump_hints " + dir +
                                      "/before.json\nstroke screen 180 150, 200 150, 220 150\ndump_hints " + dir +
                                      "/after.json\nsave\n");
    std::string err;
    REQUIRE(run_viewer({session, "--script", dir + "/d.script", "--size", "400x300", "--hide-ui"}, &err, dir) == 0);
    INFO(err);
    REQUIRE(read_session(session).frames[0].strokes().size() == 1);
    const json b = read_json(dir + "/before.json"), a = read_json(dir + "/after.json");
    if (after_dump) *after_dump = a;
    return a["triangles"].get<int>() - b["triangles"].get<int>();
  };
  auto settings = [](double d) {
    return "{\"format\":\"autosculpt.viewer-settings\",\"version\":1,\"dyntopo_detail\":" + std::to_string(d) + "}";
  };
  json fine_dump;
  const int coarse = added("dyntopo-coarse", settings(0.6), "", 1.0, nullptr);
  const int fine = added("dyntopo-fine", settings(0.08), "", 1.0, &fine_dump);
  const int by_script = added("dyntopo-script", "", "detail 0.08\n", 1.0, nullptr);
  const int large = added("dyntopo-large", settings(0.08), "", 1000.0, nullptr);
  INFO("triangles added by the stroke: detail 0.6 " << coarse << ", 0.08 " << fine << ", 0.08 set by the script "
                                                     << by_script << ", 0.08 on a scene 1000x larger " << large);
  CHECK(fine_dump["dyntopo_detail"].get<double>() == 0.08);
  CHECK(fine > 2 * coarse + 100);
  CHECK(fine > 0);
  CHECK(by_script == fine);
  // Relative to the brush radius (itself relative to the shape): the same density at any scale.
  CHECK(std::abs(large - fine) <= std::max(20, fine / 20));
}

TEST_CASE("the detail set by a script is saved beside the session and recovered from the journal; a bad settings "
          "file is reported and ignored", "[dyntopo]") {
  const std::string dir = viewer_test::scratch_dir("dyntopo-journal");
  const std::string session = copy_demo(dir);
  const std::string strokes = "stroke screen 140 110, 150 112, 160 114, 170 116, 180 118\n";
  // Journalled, then the script fails: nothing saved, the journal holds the detail and the stroke.
  write_text(dir + "/a.script", "tool none\nradius 0.04\ndetail 0.08\n" + strokes + "dump_hints " + dir +
                                    "/live.json\nframe 99\n");
  std::string err;
  REQUIRE(run_viewer({session, "--script", dir + "/a.script", "--size", "320x240", "--hide-ui"}, &err, dir) == 2);
  const auto j = editing::read_journal(editing::journal_path(session));
  REQUIRE(j);
  REQUIRE(j->records.size() == 2);
  CHECK(j->records[0].type == editing::JournalRecord::Type::Options);
  write_text(dir + "/b.script", "tool none\ndump_hints " + dir + "/recovered.json\nsave\n");
  REQUIRE(run_viewer({session, "--recover", "--script", dir + "/b.script", "--size", "320x240", "--hide-ui"}, &err,
                     dir) == 0);
  const json live = read_json(dir + "/live.json"), rec = read_json(dir + "/recovered.json");
  CHECK(rec["dyntopo_detail"].get<double>() == 0.08);
  CHECK(rec["triangles"] == live["triangles"]);
  // Saved: the settings file says 0.08, the session file is still plain format v1.
  const json settings = read_json(session + ".viewer.json");
  CHECK(settings["dyntopo_detail"].get<double>() == 0.08);
  CHECK_NOTHROW(read_session(session));
  CHECK(read_session_text(session).find("detail") == std::string::npos);
  // Reopened: the detail comes back, and the next stroke uses it.
  write_text(dir + "/c.script", "tool none\ndump_hints " + dir + "/reopened.json\n");
  REQUIRE(run_viewer({session, "--script", dir + "/c.script", "--size", "320x240", "--hide-ui"}, &err, dir) == 0);
  CHECK(read_json(dir + "/reopened.json")["dyntopo_detail"].get<double>() == 0.08);
  // A malformed settings file: the session still opens with the default, and stderr says why.
  write_text(session + ".viewer.json", "{\"format\":\"autosculpt.viewer-settings\",\"version\":1,\"dyntopo_detail\":-3}");
  REQUIRE(run_viewer({session, "--script", dir + "/c.script", "--size", "320x240", "--hide-ui"}, &err, dir) == 0);
  CHECK(err.find("viewer settings ignored") != std::string::npos);
  CHECK(err.find("dyntopo_detail") != std::string::npos);
  CHECK(read_json(dir + "/reopened.json")["dyntopo_detail"].get<double>() == 0.25);
  // With autosaves (which cannot hold the detail, the journal restarted on them does): recovery still has it.
  const std::string dir3 = viewer_test::scratch_dir("dyntopo-autosave");
  const std::string session3 = copy_demo(dir3);
  write_text(dir3 + "/a.script", "tool none\nradius 0.04\ndetail 0.08\n" + strokes + "sleep 300\n" +
                                     "stroke screen 140 130, 150 132, 160 134, 170 136, 180 138\nsleep 300\ndump_hints " +
                                     dir3 + "/live.json\nframe 99\n");
  REQUIRE(run_viewer({session3, "--script", dir3 + "/a.script", "--size", "320x240", "--hide-ui", "--autosave", "0.1"},
                     &err, dir3) == 2);
  const auto j3 = editing::read_journal(editing::journal_path(session3));
  REQUIRE(j3);
  CHECK(j3->base != "session");
  write_text(dir3 + "/b.script", "tool none\ndump_hints " + dir3 + "/recovered.json\n");
  REQUIRE(run_viewer({session3, "--recover", "--script", dir3 + "/b.script", "--size", "320x240", "--hide-ui"}, &err,
                     dir3) == 0);
  const json live3 = read_json(dir3 + "/live.json"), rec3 = read_json(dir3 + "/recovered.json");
  CHECK(rec3["dyntopo_detail"].get<double>() == 0.08);
  CHECK(rec3["triangles"] == live3["triangles"]);
  // Out of range in a script: refused before anything runs.
  write_text(dir + "/d.script", "detail 0\n");
  CHECK(run_viewer({session, "--script", dir + "/d.script", "--size", "320x240", "--hide-ui"}, &err, dir) == 2);
  CHECK(err.find("detail must be in") != std::string::npos);
}

namespace {
// The interactive viewer under test, driven through the X server with xdotool.
struct LiveViewer {
  pid_t pid = -1;
  std::string w, log;
  LiveViewer(const std::string& session, const std::string& dir, const std::string& size = "800x600") {
    log = dir + "/live-stderr.txt";
    pid = fork();
    if (pid == 0) {
      if (!freopen(log.c_str(), "w", stderr)) _exit(127);
      execl(AUTOSCULPT_VIEWER, AUTOSCULPT_VIEWER, session.c_str(), "--size", size.c_str(), "--autosave", "0",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    const std::string wid = dir + "/window.txt";
    if (pid > 0 && sh("timeout 20 xdotool search --sync --name 'autosculpt viewer' | head -1 > '" + wid + "'") == 0)
      std::ifstream(wid) >> w;
    if (!w.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      sh("xdotool windowfocus --sync " + w);
    }
  }
  ~LiveViewer() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
  static int sh(const std::string& cmd) { return std::system(cmd.c_str()); }
  bool ok() const { return !w.empty(); }
  std::string err() const {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Held for a few frames (ImGui 1.86 reads the key state once per frame; llvmpipe
  // frames take long on a loaded machine), shorter than the X server's autorepeat delay.
  void press(const std::string& keys) {
    sh("xdotool keydown --window " + w + " " + keys + " sleep 0.4 keyup --window " + w + " " + keys);
  }
  void type(const std::string& text) { sh("xdotool type --window " + w + " --delay 15 '" + text + "'"); }
  // Waits until stderr has `what` after offset `from` (the length of stderr before the action).
  bool wait_err(const std::string& what, std::size_t from, int ms = 8000) {
    for (int i = 0; i < ms / 20; ++i) {
      const std::string e = err();
      if (e.size() > from && e.find(what, from) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  // Opens a file dialog with `keys`, enters `path` and confirms with Return.
  bool dialog(const std::string& keys, const std::string& path, const std::string& expect) {
    const std::size_t from = err().size();
    press(keys);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    type(path);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return confirm(expect, from);
  }
  // Return until stderr says `expect` (a loaded machine may render a frame slower
  // than a key press: once the dialog has acted, another Return does nothing).
  bool confirm(const std::string& expect, std::size_t from) {
    for (int attempt = 0; attempt < 4; ++attempt) {
      press("Return");
      if (wait_err(expect, from, 4000)) return true;
    }
    return false;
  }
};
}  // namespace

TEST_CASE("the file dialogs open, save as, import and export through real X input; bad files give clear errors and "
          "lose nothing", "[dialogs]") {
  REQUIRE(std::system("command -v xdotool >/dev/null") == 0);
  const std::string dir = viewer_test::scratch_dir("dialogs");
  const std::string session = copy_demo(dir);
  write_text(dir + "/broken.autosculpt.json", "{\"format\": \"autosculpt.session\", \"version\": 1, \"frames\": [");
  write_text(dir + "/broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  write_text(dir + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n");
  LiveViewer v(session, dir);
  REQUIRE(v.ok());
  const std::size_t frames = read_session(session).frames.size();
  // Open: a missing file, then a malformed one: errors, the demo stays open.
  CHECK(v.dialog("ctrl+o", dir + "/missing.autosculpt.json", "open failed"));
  CHECK(v.err().find("missing.autosculpt.json") != std::string::npos);
  CHECK(v.err().find("cannot open") != std::string::npos);
  // The dialog stays open after an error, the path selected: type the next one over it.
  std::size_t from = v.err().size();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  v.press("ctrl+a");
  v.type(dir + "/broken.autosculpt.json");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK(v.confirm("open failed", from));
  CHECK(v.err().find("broken.autosculpt.json", from) != std::string::npos);
  v.press("Escape");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  // A stroke by mouse: unsaved work, in the journal.
  v.sh("xdotool mousemove --window " + v.w + " 530 230");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  v.sh("xdotool mousedown 1");
  for (int x = 540; x <= 600; x += 10) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    v.sh("xdotool mousemove --window " + v.w + " " + std::to_string(x) + " 236");
  }
  v.sh("xdotool mouseup 1");
  for (int i = 0; i < 200; ++i) {
    const auto j = editing::read_journal(editing::journal_path(session));
    if (j && j->records.size() == 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto stroked = editing::read_journal(editing::journal_path(session));
  REQUIRE(stroked);
  REQUIRE(stroked->records.size() == 1);

  // Import: a malformed mesh, then a good one (a new frame).
  CHECK(v.dialog("ctrl+i", dir + "/broken.obj", "import failed"));
  CHECK(v.err().find("broken.obj") != std::string::npos);
  from = v.err().size();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  v.press("ctrl+a");
  v.type(dir + "/tri.obj");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK(v.confirm("imported", from));

  // Save as: the new file has the stroke and the imported frame; the old file's journal is gone with it.
  const std::string saved = dir + "/saved-as.autosculpt.json";
  CHECK(v.dialog("ctrl+shift+s", saved, "saved as"));
  const Session s = read_session(saved);
  CHECK(s.frames.size() == frames + 1);
  CHECK(s.frames.back().start.kind == StartShape::Kind::Mesh);
  CHECK(s.frames[frames - 1].strokes().size() == read_session(kDemo).frames.back().strokes().size() + 1);
  CHECK_FALSE(editing::read_journal(editing::journal_path(session)));
  CHECK(read_session(session).frames.size() == frames);  // the original file is as it was

  // Export glTF: into a folder that does not exist (an error), then next to the session.
  CHECK(v.dialog("ctrl+e", dir + "/no/such/folder/anim.glb", "export failed"));
  from = v.err().size();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  v.press("ctrl+a");
  v.type(dir + "/anim.glb");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK(v.confirm("exported", from));
  std::ifstream glb(dir + "/anim.glb", std::ios::binary);
  char magic[4] = {};
  glb.read(magic, 4);
  CHECK(std::string(magic, 4) == "glTF");

  // Overwriting asks first: the first OK only warns, the second writes.
  CHECK(v.dialog("ctrl+e", dir + "/anim.glb", "exists: OK again to overwrite"));
  from = v.err().size();
  CHECK_FALSE(v.wait_err("exported", from, 600));
  CHECK(v.confirm("exported", from));

  // Unsaved work on the saved-as session (a stroke), then Open another: the work stays in its journal.
  v.sh("xdotool mousemove --window " + v.w + " 530 250");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  v.sh("xdotool mousedown 1");
  for (int x = 540; x <= 600; x += 10) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    v.sh("xdotool mousemove --window " + v.w + " " + std::to_string(x) + " 256");
  }
  v.sh("xdotool mouseup 1");
  for (int i = 0; i < 200; ++i) {
    const auto j = editing::read_journal(editing::journal_path(saved));
    if (j && !j->records.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  CHECK(v.dialog("ctrl+o", session, "opened"));
  CHECK(v.err().find("stays in its journal") != std::string::npos);
  const auto kept = editing::read_journal(editing::journal_path(saved));
  REQUIRE(kept);
  CHECK(kept->records.size() >= 1);
  INFO(v.err());
}

namespace {
// The shape's pixels in the interactive viewer's canvas (right of the tools
// panel, between the menu bar and the timeline): count, centroid, box.
struct ShapeStats {
  int n = 0;
  double cx = 0, cy = 0;
  int x0 = 1 << 30, x1 = -1, y0 = 1 << 30, y1 = -1;
};
ShapeStats canvas_shape(const Image& im) {
  ShapeStats s;
  for (int y = 30; y < im.h - 150; ++y)
    for (int x = 312; x < im.w - 4; ++x) {
      if (background(im.at(x, y))) continue;
      ++s.n;
      s.cx += x, s.cy += y;
      s.x0 = std::min(s.x0, x), s.x1 = std::max(s.x1, x), s.y0 = std::min(s.y0, y), s.y1 = std::max(s.y1, y);
    }
  if (s.n) s.cx /= s.n, s.cy /= s.n;
  return s;
}
}  // namespace

TEST_CASE("a real mouse pans (shift + middle drag) and zooms (scroll) the camera", "[camera_mouse]") {
  REQUIRE(std::system("command -v xdotool >/dev/null") == 0);
  const std::string dir = viewer_test::scratch_dir("camera_mouse");
  const std::string session = copy_demo(dir);
  LiveViewer v(session, dir);
  REQUIRE(v.ok());
  int shots = 0;
  auto shot = [&]() {
    const std::size_t from = v.err().size();
    v.press("F12");
    const std::string path = session + ".screenshot-" + std::to_string(++shots) + ".png";
    REQUIRE(v.wait_err("wrote " + path, from));
    return canvas_shape(load_png(path));
  };
  auto drag = [&](int button, const std::string& modifier, int x0, int y0, int x1, int y1) {
    v.sh("xdotool mousemove --window " + v.w + " " + std::to_string(x0) + " " + std::to_string(y0));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (!modifier.empty()) v.sh("xdotool keydown " + modifier);
    v.sh("xdotool mousedown " + std::to_string(button));
    for (int k = 1; k <= 6; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
      v.sh("xdotool mousemove --window " + v.w + " " + std::to_string(x0 + (x1 - x0) * k / 6) + " " +
           std::to_string(y0 + (y1 - y0) * k / 6));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    v.sh("xdotool mouseup " + std::to_string(button));
    if (!modifier.empty()) v.sh("xdotool keyup " + modifier);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  };
  auto scroll = [&](int button, int clicks) {
    v.sh("xdotool mousemove --window " + v.w + " 560 250");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    for (int k = 0; k < clicks; ++k) {
      v.sh("xdotool click " + std::to_string(button));
      std::this_thread::sleep_for(std::chrono::milliseconds(60));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  };
  const ShapeStats a = shot();
  REQUIRE(a.n > 2000);
  // Pan: shift + middle drag by (+60, +40) pixels: the shape follows the mouse, same size.
  drag(2, "shift", 520, 200, 580, 240);
  const ShapeStats b = shot();
  INFO("centroid " << a.cx << "," << a.cy << " -> " << b.cx << "," << b.cy << "; pixels " << a.n << " -> " << b.n);
  // (Unloaded: (61, 40) for the drag's (60, 40). On a loaded machine some of the drag's first
  // motion events can land before the press is seen, so only the direction and a good part of it.)
  CHECK(b.cx - a.cx > 20);
  CHECK(b.cx - a.cx < 80);
  CHECK(b.cy - a.cy > 12);
  CHECK(b.cy - a.cy < 55);
  CHECK((b.cy - a.cy) / (b.cx - a.cx) == Approx(40.0 / 60.0).margin(0.25));
  CHECK(std::abs(b.n - a.n) < 0.1 * a.n);
  // Scroll up zooms in: the shape grows about the view centre; scroll down gives the size back.
  scroll(4, 2);
  const ShapeStats c = shot();
  INFO("after zoom in: pixels " << c.n << ", height " << c.y1 - c.y0 << " (was " << b.y1 - b.y0 << ")");
  CHECK(c.n > 1.4 * b.n);
  CHECK(c.y1 - c.y0 > 1.15 * (b.y1 - b.y0));
  scroll(5, 2);
  const ShapeStats d = shot();
  INFO("after zoom out: pixels " << d.n);
  CHECK(std::abs(d.n - b.n) < 0.05 * b.n);
  CHECK(std::abs(d.cx - b.cx) < 3);
  // A middle drag without shift orbits instead: the picture changes but the shape stays where it is.
  drag(2, "", 520, 200, 600, 200);
  const ShapeStats e = shot();
  INFO("after orbit: centroid " << e.cx << "," << e.cy);
  {
    const Image before = load_png(session + ".screenshot-" + std::to_string(shots - 1) + ".png"),
                after = load_png(session + ".screenshot-" + std::to_string(shots) + ".png");
    int differ = 0;
    for (int y = 30; y < before.h - 150; ++y)
      for (int x = 312; x < before.w - 4; ++x) {
        const unsigned char *p = before.at(x, y), *q = after.at(x, y);
        differ += std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 30;
      }
    INFO("pixels changed by the orbit: " << differ << " of the shape's " << d.n);
    CHECK(differ > 0.05 * d.n);
  }
  CHECK(std::abs(e.cy - d.cy) < 30);  // the arms turn, the body stays: far less than the pan's 40
  CHECK(std::abs(e.cx - d.cx) < 30);
}
