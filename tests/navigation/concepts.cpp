#include <bimanual/navigation/astar.hpp>
#include <bimanual/navigation/concepts.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/navigation/straight_line.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

// A user's own navigator: everything is 3 m away along a made-up corridor.
struct CorridorNavigator {
  NavigationPath path(const Pose& from, const Vec3& to) const {
    NavigationPath p;
    p.status = PathStatus::ok;
    p.waypoints = {from.position, Vec3(from.position.x(), 0.0, to.z()), to};
    p.length = 3.0;
    return p;
  }
};

// An engine result type that converts to the library's path.
struct EnginePath {
  double metres = 0.0;
  operator NavigationPath() const {  // NOLINT(google-explicit-constructor): the conversion is the point
    NavigationPath p;
    p.status = PathStatus::ok;
    p.length = metres;
    return p;
  }
};
struct EngineNavigator {
  EnginePath path(const Pose&, const Vec3&) const { return EnginePath{1.5}; }
};

struct NoPathMember {
  double distance(const Pose&, const Vec3&) const { return 0.0; }
};
struct WrongReturnType {
  double path(const Pose&, const Vec3&) const { return 0.0; }
};
struct NonConstPath {
  NavigationPath path(const Pose&, const Vec3&) { return {}; }
};
struct WrongArguments {
  NavigationPath path(const std::string&) const { return {}; }
};

} // namespace

static_assert(Navigator<GridNavigator>, "the shipped grid A* is a Navigator");
static_assert(Navigator<StraightLineNavigator>, "straight-line walking is a Navigator");
static_assert(Navigator<SceneNavigator>, "the scene's navigator is a Navigator");
static_assert(Navigator<CorridorNavigator>, "a minimal user type with path(from, to) is a Navigator");
static_assert(Navigator<EngineNavigator>, "a result convertible to NavigationPath is enough");
static_assert(!Navigator<NoPathMember>, "a type without path(from, to) is not a Navigator");
static_assert(!Navigator<WrongReturnType>, "path(from, to) must answer with a NavigationPath");
static_assert(!Navigator<NonConstPath>, "path(from, to) must be callable on a const navigator");
static_assert(!Navigator<WrongArguments>, "path must take a pose and a position");
static_assert(!Navigator<int>, "an int is not a Navigator");

static_assert(detail::has_path_query<WrongReturnType> && !detail::path_query_returns_navigation_path<WrongReturnType>,
              "the return-type check is what rejects WrongReturnType");
static_assert(!detail::has_path_query<NoPathMember>, "the member check is what rejects NoPathMember");

TEST_CASE("a user navigator answers through the concept like the shipped one") {
  auto length_via = [](const auto& nav) {
    static_assert(Navigator<std::decay_t<decltype(nav)>>);
    const NavigationPath p = nav.path(Pose{}, Vec3(0.0, 0.0, 2.0));
    return p.length;
  };
  CHECK(length_via(CorridorNavigator{}) == 3.0);
  CHECK(length_via(EngineNavigator{}) == 1.5);
  CHECK(length_via(StraightLineNavigator{}) == doctest::Approx(2.0));
}

TEST_CASE("every path status has its own message") {
  const PathStatus all[] = {PathStatus::ok,           PathStatus::start_outside, PathStatus::goal_outside,
                            PathStatus::start_blocked, PathStatus::goal_blocked, PathStatus::unreachable};
  for (PathStatus a : all)
    for (PathStatus b : all)
      if (a != b) CHECK(to_string(a) != to_string(b));
  CHECK(to_string(PathStatus::goal_blocked) == "the goal lies in a blocked cell");
}

TEST_CASE("a failed path carries its status and nothing else") {
  const NavigationPath p = failed_path(PathStatus::unreachable);
  CHECK_FALSE(p.ok());
  CHECK_FALSE(static_cast<bool>(p));
  CHECK(p.waypoints.empty());
  CHECK(p.length == 0.0);
}
