// Tests of viewer/viewer_options.h: the command line.
#include "viewer_options.h"

#include <catch2/catch.hpp>

#include "autosculpt/core/error.h"

using namespace autosculpt;
using namespace autosculpt::viewer;

namespace {
ViewerOptions parse(std::vector<const char*> a) {
  a.insert(a.begin(), "autosculpt-viewer");
  return parse_viewer_options(static_cast<int>(a.size()), a.data());
}
}  // namespace

TEST_CASE("the command line parses", "[options]") {
  const ViewerOptions o = parse({"s.json", "--screenshot", "a.png", "--frames", "5", "--size", "320x200", "--hide-ui",
                                 "--recover", "--script", "x.script"});
  CHECK(o.session == "s.json");
  CHECK(o.screenshot == "a.png");
  CHECK(o.frames == 5);
  CHECK(o.width == 320);
  CHECK(o.height == 200);
  CHECK(o.hide_ui);
  CHECK(o.recover);
  CHECK(o.script == "x.script");
  CHECK(o.headless());
  CHECK_FALSE(parse({"s.json"}).headless());
  CHECK(parse({"--help"}).help);
}

TEST_CASE("bad command lines are errors", "[options]") {
  CHECK_THROWS_AS(parse({}), Error);
  CHECK_THROWS_AS(parse({"a", "b"}), Error);
  CHECK_THROWS_AS(parse({"a", "--frames"}), Error);
  CHECK_THROWS_AS(parse({"a", "--frames", "0"}), Error);
  CHECK_THROWS_AS(parse({"a", "--frames", "3x"}), Error);
  CHECK_THROWS_AS(parse({"a", "--size", "100"}), Error);
  CHECK_THROWS_AS(parse({"a", "--size", "10x10"}), Error);
  CHECK_THROWS_AS(parse({"a", "--bogus"}), Error);
  CHECK_THROWS_AS(parse({"a", "--recover", "--discard-journal"}), Error);
  CHECK_THROWS_AS(parse({"a", "--autosave", "-1"}), Error);
}
