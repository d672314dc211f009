#include <catch2/catch.hpp>
#include <jndmesh/jndmesh.hpp>
TEST_CASE("placeholder io") { REQUIRE(true); }
