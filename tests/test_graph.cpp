#include <doctest/doctest.h>

#include "texbake/graph.h"

TEST_CASE("placeholder compile check") { CHECK(true); }
