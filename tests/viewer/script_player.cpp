// Tests of viewer/script_player.h: every action parses, and bad lines are
// errors naming the file and line before anything runs.
#include "script_player.h"

#include <catch2/catch.hpp>

#include "autosculpt/core/error.h"

using namespace autosculpt;
using namespace autosculpt::viewer;
using V = ScriptAction::Verb;

TEST_CASE("a script with every action parses", "[script]") {
  const char* text =
      "# a comment\n"
      "brush clay\n"
      "brush select\n"
      "manipulate rotate\n"
      "radius 0.05\n"
      "strength 0.7\n"
      "symmetry xz\n"
      "pressure_gamma 1.5\n"
      "stroke screen 10 20, 30 40 0.5 ,50 60   # trailing comment\n"
      "stroke world 0 0 1, 0.1 0 1\n"
      "mouse down 1 2\n"
      "mouse move 3 4\n"
      "mouse up 3 4\n"
      "pen_axis 0 1024\n"
      "pen down 5 6 100\n"
      "pen up 5 6\n"
      "key ctrl+shift+z\n"
      "frame 4\n"
      "add_frame copy 8 4\n"
      "add_frame base 12\n"
      "play on\nfps 24\ninbetweens 3\nonion on\nonion_count 2\nwireframe off\n"
      "camera orbit 10 -5\ncamera pan 1 2\ncamera zoom 1.5\ncamera frame\n"
      "tool across\ntool none\nwait_hints\nsleep 10\naccept_all\nnext_alternative\nundo\nredo\n"
      "save\nsave out.json\nopen other.json\nexport a.glb\nimport m.obj\nscreenshot s.png\ndump_hints h.json\nquit\n";
  const std::vector<ScriptAction> a = parse_script(text, "t.script");
  REQUIRE(a.size() == 45);
  CHECK(a[0].verb == V::Brush);
  CHECK(a[0].line == 2);
  CHECK(a[7].verb == V::StrokeScreen);
  REQUIRE(a[7].points.size() == 3);
  CHECK(a[7].points[0].z() == -1.0);  // no pressure given
  CHECK(a[7].points[1].z() == 0.5);
  CHECK(a[7].points[2].x() == 50);
  CHECK(a[8].verb == V::StrokeWorld);
  CHECK(a[8].points[1] == Vec3(0.1, 0, 1));
  CHECK(a[13].verb == V::Pen);
  CHECK(a[13].numbers == std::vector<double>{5, 6, 100});
  CHECK(a[14].numbers.size() == 3);  // pen up: pressure 0
  CHECK(a[17].word == "copy");
  CHECK(a[17].numbers == std::vector<double>{8, 4});
  CHECK(a[19].on);
  CHECK(a[19].verb == V::Play);
  CHECK(a.back().verb == V::Quit);
}

TEST_CASE("bad lines are errors naming file and line", "[script]") {
  const std::pair<const char*, const char*> bad[] = {
      {"teleport 1 2", "unknown action"},
      {"brush hammer", "unknown brush"},
      {"manipulate twist", "translate, rotate or scale"},
      {"radius 0", "radius"},
      {"radius 2", "radius"},
      {"radius abc", "not a finite number"},
      {"radius nan", "not a finite number"},
      {"strength 1.5", "strength"},
      {"stroke screen 1 2", "at least two points"},
      {"stroke screen 1 2, 3", "screen point"},
      {"stroke screen 1 2 3 4, 5 6", "screen point"},
      {"stroke screen 1 2 7, 5 6", "pressure"},
      {"stroke world 1 2, 3 4", "world point"},
      {"stroke sideways 1 2, 3 4", "stroke screen"},
      {"mouse press 1 2", "down, move or up"},
      {"pen down 1", "argument"},
      {"pen_axis 5 5", "MIN < MAX"},
      {"frame 1.5", "integer"},
      {"frame -1", ">= 0"},
      {"add_frame sideways 4", "base, copy or manipulation"},
      {"add_frame copy", "argument"},
      {"play maybe", "on or off"},
      {"camera spin 1 2", "orbit, pan, zoom or frame"},
      {"tool magic", "unknown tool"},
      {"symmetry w", "symmetry"},
      {"screenshot", "argument"},
      {"undo now", "argument"},
  };
  for (const auto& [line, why] : bad) {
    INFO(line);
    const std::string text = std::string("brush clay\n\n") + line + "\n";
    try {
      parse_script(text, "bad.script");
      FAIL("parsed");
    } catch (const Error& e) {
      const std::string m = e.what();
      CHECK(m.find("bad.script:3: ") == 0);
      CHECK(m.find(why) != std::string::npos);
    }
  }
}

TEST_CASE("a missing script file is an error naming it", "[script]") {
  try {
    read_script("/nonexistent/dir/x.script");
    FAIL("read");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("/nonexistent/dir/x.script") != std::string::npos);
  }
}

TEST_CASE("the workflow clone's and edit propagation's actions parse, and bad ones name the line", "[script]") {
  const std::vector<ScriptAction> a = parse_script(
      "gesture source screen 10 20, 30 40\n"
      "gesture target world 0 0 1, 0.1 0 1, 0.2 0 1\n"
      "gesture clear\n"
      "clone orientation keep\nclone size scale\n"
      "propagate pull\npropagate push within 8 12\npropagate push 4\npropagate last 3\n",
      "c.script");
  REQUIRE(a.size() == 9);
  CHECK(a[0].verb == V::Gesture);
  CHECK(a[0].word == "source");
  CHECK_FALSE(a[0].on);
  REQUIRE(a[0].points.size() == 2);
  CHECK(a[0].points[1].x() == 30);
  CHECK(a[1].word == "target");
  CHECK(a[1].on);
  CHECK(a[1].points[2] == Vec3(0.2, 0, 1));
  CHECK(a[2].word == "clear");
  CHECK(a[3].verb == V::Clone);
  CHECK(a[3].word == "orientation keep");
  CHECK(a[4].word == "size scale");
  CHECK(a[5].verb == V::Propagate);
  CHECK(a[5].word == "pull");
  CHECK(a[6].word == "push");
  CHECK(a[6].on);
  CHECK(a[6].numbers == std::vector<double>{8, 12});
  CHECK_FALSE(a[7].on);
  CHECK(a[7].numbers == std::vector<double>{4});
  CHECK(a[8].word == "last");
  CHECK(a[8].numbers == std::vector<double>{3});
  const std::pair<const char*, const char*> bad[] = {
      {"gesture source screen 1 2", "at least two points"},
      {"gesture source screen 1 2 3, 4 5", "screen point"},
      {"gesture target world 1 2, 3 4", "world point"},
      {"gesture middle screen 1 2, 3 4", "gesture source|target"},
      {"gesture source sideways 1 2, 3 4", "gesture source|target"},
      {"gesture", "gesture source|target"},
      {"clone orientation sideways", "clone orientation"},
      {"clone size", "argument"},
      {"propagate", "propagate pull"},
      {"propagate push 1.5", "integers"},
      {"propagate last", "argument"},
      {"propagate pull 3", "argument"},
  };
  for (const auto& [line, why] : bad) {
    INFO(line);
    try {
      parse_script(std::string("tool clone\n\n") + line + "\n", "bad.script");
      FAIL("parsed");
    } catch (const Error& e) {
      const std::string m = e.what();
      CHECK(m.find("bad.script:3: ") == 0);
      CHECK(m.find(why) != std::string::npos);
    }
  }
}

TEST_CASE("key names map to GLFW key codes and modifiers", "[script]") {
  int k = 0, m = 0;
  REQUIRE(parse_key_name("ctrl+shift+z", k, m));
  CHECK(k == 'Z');  // GLFW_KEY_Z is the ASCII code
  CHECK(m == (0x0002 | 0x0001));  // GLFW_MOD_CONTROL | GLFW_MOD_SHIFT
  REQUIRE(parse_key_name("a", k, m));
  CHECK(k == 'A');
  CHECK(m == 0);
  CHECK_FALSE(parse_key_name("hyper+a", k, m));
  CHECK_FALSE(parse_key_name("f13", k, m));
}
