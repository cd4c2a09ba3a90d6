// autosculpt clone: the workflow clone from the command line.
#include <cctype>
#include <cmath>
#include <climits>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "autosculpt/autocomplete/workflow_clone.h"
#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "cli/session_output.h"

using namespace autosculpt;

namespace {

constexpr const char* kUsage =
    "usage: autosculpt clone SESSION --source-gesture GESTURE --target-gesture GESTURE\n"
    "                        [--orientation follow|keep] [--size keep|scale]\n"
    "                        [--radius R] -o OUT.autosculpt.json\n"
    "Clones the strokes under a source gesture to where a target gesture says, in\n"
    "the same frame or another one. Each sample keeps its normalised arc length\n"
    "along the gesture and its offset in the gesture's frame (tangent, surface\n"
    "normal, binormal); the clones are put on the target frame's surface, applied\n"
    "with the real brushes and recorded with origin \"clone\".\n"
    "A GESTURE is either\n"
    "  FRAME:x,y,z;x,y,z;...  a timeline index and two or more points (scene units),\n"
    "                         e.g. '0:0.9,0,0.4;0.8,0.4,0.4;0.6,0.7,0.4' (quote the ';')\n"
    "  @FILE.json             a file {\"frame\": K, \"points\": [[x,y,z], ...],\n"
    "                         \"normals\": [[x,y,z], ...] (optional), \"radius\": R (optional)}\n"
    "Gesture points are projected onto their frame's surface first.\n"
    "  --source-gesture G    marks the strokes (required)\n"
    "  --target-gesture G    where they go (required)\n"
    "  --orientation O       follow: offsets turn with the target gesture (default);\n"
    "                        keep: offsets keep their direction in space\n"
    "  --size S              keep: radii unchanged (default); scale: radii and offsets\n"
    "                        scaled by the target/source gesture length ratio\n"
    "  --radius R            the source gesture's radius: strokes with at least half\n"
    "                        their samples within R (plus their own radius) of it are\n"
    "                        cloned (default: the file's, else 2 median brush radii)\n"
    "  -o, --output FILE     the session written (atomically); mesh files are\n"
    "                        referenced when FILE is in SESSION's folder, inlined otherwise\n"
    "Exit status: 0 success, 2 bad input or usage (one line on stderr), 1 internal error.\n";

struct ParsedGesture {
  long long frame = -1;
  CloneGesture g;
};

std::string trimmed(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

Vec3 parse_point(const std::string& s, const std::string& what) {
  Vec3 p;
  std::size_t at = 0;
  for (int c = 0; c < 3; ++c) {
    const std::size_t comma = s.find(',', at);
    if ((c < 2) == (comma == std::string::npos))
      throw cli::UsageError(what + ": '" + s + "' is not a point x,y,z");
    p[c] = cli::parse_double(trimmed(s.substr(at, c < 2 ? comma - at : std::string::npos)), what);
    at = comma + 1;
  }
  return p;
}

Vec3 json_point(const nlohmann::json& v, const std::string& what) {
  if (!v.is_array() || v.size() != 3) throw cli::UsageError(what + ": expected an array of 3 numbers");
  Vec3 p;
  for (int c = 0; c < 3; ++c) {
    if (!v[static_cast<std::size_t>(c)].is_number()) throw cli::UsageError(what + ": expected an array of 3 numbers");
    p[c] = v[static_cast<std::size_t>(c)].get<double>();
    if (!std::isfinite(p[c])) throw cli::UsageError(what + ": not a finite number");
  }
  return p;
}

ParsedGesture parse_gesture(const std::string& spec, const std::string& what) {
  ParsedGesture out;
  if (!spec.empty() && spec[0] == '@') {
    const std::string path = spec.substr(1);
    if (path.empty()) throw cli::UsageError(what + ": '@' needs a file name");
    const std::string text = read_file_bytes(path);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw Error(path, "", std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) throw Error(path, "", "expected an object with \"frame\" and \"points\"");
    if (!j.contains("frame") || !j["frame"].is_number_integer())
      throw Error(path, "frame", "required: the timeline index of the gesture's frame");
    out.frame = j["frame"].get<long long>();
    if (!j.contains("points") || !j["points"].is_array())
      throw Error(path, "points", "required: an array of [x,y,z] points");
    for (std::size_t i = 0; i < j["points"].size(); ++i)
      out.g.points.push_back(json_point(j["points"][i], path + ": points[" + std::to_string(i) + "]"));
    if (j.contains("normals")) {
      if (!j["normals"].is_array()) throw Error(path, "normals", "expected an array of [x,y,z] normals");
      for (std::size_t i = 0; i < j["normals"].size(); ++i)
        out.g.normals.push_back(json_point(j["normals"][i], path + ": normals[" + std::to_string(i) + "]"));
    }
    if (j.contains("radius")) {
      if (!j["radius"].is_number() || !(j["radius"].get<double>() > 0))
        throw Error(path, "radius", "expected a number > 0");
      out.g.radius = j["radius"].get<double>();
    }
    return out;
  }
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos)
    throw cli::UsageError(what + ": expected FRAME:x,y,z;x,y,z;... or @FILE.json (see --help)");
  out.frame = cli::parse_int(trimmed(spec.substr(0, colon)), what + " frame");
  std::size_t at = colon + 1;
  while (at < spec.size()) {
    const std::size_t semi = spec.find(';', at);
    const std::string item = spec.substr(at, semi == std::string::npos ? std::string::npos : semi - at);
    bool blank = true;
    for (char c : item) blank = blank && std::isspace(static_cast<unsigned char>(c));
    if (!blank) out.g.points.push_back(parse_point(item, what));
    if (semi == std::string::npos) break;
    at = semi + 1;
  }
  return out;
}

CloneGesture resolve(const Session& s, ParsedGesture p, const std::string& what) {
  const int pos = p.frame < 0 || p.frame > INT_MAX ? -1 : s.find_frame(static_cast<int>(p.frame));
  if (pos < 0) throw cli::UsageError(what + ": frame " + std::to_string(p.frame) + " is not in the session");
  if (p.g.points.size() < 2)
    throw cli::UsageError(what + ": needs at least two points, got " + std::to_string(p.g.points.size()));
  p.g.frame = pos;
  return p.g;
}

int run(const std::vector<std::string>& argv) {
  cli::Args a(argv, "clone", kUsage);
  if (a.help()) return 0;
  const std::string src_s = a.value("--source-gesture", true);
  const std::string dst_s = a.value("--target-gesture", true);
  const std::string orient = a.value("--orientation");
  const std::string size = a.value("--size");
  const std::string radius_s = a.value("--radius");
  std::string out = a.value("-o");
  const std::string out_long = a.value("--output");
  if (!out.empty() && !out_long.empty()) throw cli::UsageError("clone: give -o or --output, not both");
  if (out.empty()) out = out_long;
  if (out.empty()) throw cli::UsageError("clone: -o OUT.autosculpt.json is required (see --help)");
  a.expect_positionals(1, "SESSION");
  a.finish();

  CloneOptions opt;
  if (orient == "keep") opt.orientation = CloneOrientation::Keep;
  else if (!orient.empty() && orient != "follow")
    throw cli::UsageError("--orientation: '" + orient + "' is not follow or keep");
  if (size == "scale") opt.size = CloneSize::ScaleWithLength;
  else if (!size.empty() && size != "keep") throw cli::UsageError("--size: '" + size + "' is not keep or scale");
  double radius = 0;
  if (!radius_s.empty()) {
    radius = cli::parse_double(radius_s, "--radius");
    if (!(radius > 0)) throw cli::UsageError("--radius: must be > 0");
  }
  ParsedGesture ps = parse_gesture(src_s, "--source-gesture");
  const ParsedGesture pt = parse_gesture(dst_s, "--target-gesture");
  if (radius > 0) ps.g.radius = radius;

  const std::string& in = a.positional(0);
  const Session session = cli::load_session(in);
  const CloneGesture source = resolve(session, ps, "--source-gesture");
  const CloneGesture target = resolve(session, pt, "--target-gesture");

  CloneTool tool(opt);
  try {
    tool.set_source(session, source);
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  const int sframe = session.frames[static_cast<std::size_t>(source.frame)].index;
  if (tool.marked().empty())
    throw cli::UsageError("--source-gesture: no stroke of frame " + std::to_string(sframe) +
                          " lies under the gesture (try a larger --radius)");
  Suggestion clone;
  try {
    clone = tool.set_target(session, target);
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }

  SculptDocument doc(session);
  doc.set_current_frame(clone.frame);
  double conf = 0;
  for (const SuggestedStroke& ss : clone.strokes) {
    Stroke st = ss.stroke;
    st.id = 0;
    st.origin = StrokeOrigin::Clone;
    st.has_origin = true;
    doc.apply(st);
    conf += ss.confidence;
  }
  Session result = doc.session();
  cli::relocate_mesh_references(result, in, out);
  write_session(result, out);
  std::printf("cloned %zu strokes of frame %d to frame %d, mean confidence %.2f: wrote %s\n", clone.strokes.size(),
              sframe, session.frames[static_cast<std::size_t>(clone.frame)].index,
              clone.strokes.empty() ? 0.0 : conf / static_cast<double>(clone.strokes.size()), out.c_str());
  return 0;
}

const cli::Registrar reg("clone", "SESSION --source-gesture G --target-gesture G -o OUT.autosculpt.json",
                         "clone the strokes under a gesture to another gesture's place", run);

}  // namespace
