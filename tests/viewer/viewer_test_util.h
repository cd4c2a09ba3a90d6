#pragma once
// Helpers shared by the viewer's tests: the editing tests' scratch folders and
// small sessions (tests/editing/editing_test_util.h), under the viewer's name.
#include "../editing/editing_test_util.h"

namespace viewer_test {
using namespace editing_test;
}  // namespace viewer_test
