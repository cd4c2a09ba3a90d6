// Tests of editing/suggestion_lifecycle.h: only a shown suggestion of the
// newest request can be accepted; answers to older requests are dropped.
#include "autosculpt/editing/suggestion_lifecycle.h"

#include <catch2/catch.hpp>

#include "autosculpt/core/error.h"

using namespace autosculpt;
using namespace autosculpt::editing;
using S = SuggestionState;

TEST_CASE("request, show, accept", "[lifecycle]") {
  SuggestionLifecycle l;
  CHECK(l.state() == S::None);
  CHECK_THROWS_AS(l.accept_all(), Error);  // nothing shown
  const long g = l.request();
  CHECK(l.state() == S::Requested);
  CHECK_FALSE(l.can_accept());
  CHECK_THROWS_AS(l.accept_part(), Error);
  CHECK(l.deliver(g));
  CHECK(l.state() == S::Shown);
  l.accept_part();
  CHECK(l.state() == S::AcceptedPart);
  CHECK_THROWS_AS(l.accept_all(), Error);  // accepted already: a new request first
  CHECK(l.deliver(l.request()));
  l.accept_all();
  CHECK(l.state() == S::AcceptedAll);
  CHECK(l.counts().accepted_part == 1);
  CHECK(l.counts().accepted_all == 1);
}

TEST_CASE("a stale suggestion cannot be accepted, and an old answer is dropped", "[lifecycle]") {
  SuggestionLifecycle l;
  const long g1 = l.request();
  REQUIRE(l.deliver(g1));
  const long g2 = l.request();  // the document changed: the shown one is stale
  CHECK(l.state() == S::Stale);
  CHECK_THROWS_AS(l.accept_all(), Error);
  CHECK_THROWS_AS(l.accept_part(), Error);
  CHECK_FALSE(l.deliver(g1));  // an answer for the old state
  CHECK(l.state() == S::Stale);
  CHECK(l.counts().dropped == 1);
  const long g3 = l.request();
  CHECK_FALSE(l.deliver(g2));
  CHECK(l.deliver(g3));
  CHECK(l.can_accept());
  CHECK(g1 < g2);
  CHECK(g2 < g3);
}

TEST_CASE("ignoring: a shown or stale suggestion the user moved away from", "[lifecycle]") {
  SuggestionLifecycle l;
  l.ignore();  // nothing: nothing changes
  CHECK(l.state() == S::None);
  REQUIRE(l.deliver(l.request()));
  l.ignore();
  CHECK(l.state() == S::Ignored);
  CHECK_THROWS_AS(l.accept_all(), Error);
  CHECK(l.counts().ignored == 1);
  l.request();
  l.ignore();  // a request nobody waits for any more
  CHECK(l.state() == S::None);
  CHECK(to_string(S::AcceptedPart) == "accepted part");
}
