#include <bimanual/core/points.hpp>
#include <bimanual/graph/describe.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

using namespace bimanual;

namespace {

ObjectPoint op(point_id id, std::string label, double x, double y, double z) {
  ObjectPoint o;
  o.id = id;
  o.label = std::move(label);
  o.position = Vec3(x, y, z);
  return o;
}

// A kitchen corner and a shop: lunch-box shelf next to the microwave, cups next to the coffee machine.
std::vector<ObjectPoint> kitchen() {
  return {op(7, "trash bin", 9, 0, 1), op(4, "microwave", 2.5, 1, 4), op(6, "cup shelf", -1, 0.5, 2.5),
          op(3, "shelf with lunch boxes", 2, 0, 4), op(5, "coffee machine", -1.25, 0.5, 2)};
}

constexpr std::string_view kitchen_text =
    "Object points within 1.5 m of each other (3D distance) are adjacent.\n"
    "3: shelf with lunch boxes at (2.00, 0.00, 4.00); adjacent: 4 (microwave)\n"
    "4: microwave at (2.50, 1.00, 4.00); adjacent: 3 (shelf with lunch boxes)\n"
    "5: coffee machine at (-1.25, 0.50, 2.00); adjacent: 6 (cup shelf)\n"
    "6: cup shelf at (-1.00, 0.50, 2.50); adjacent: 5 (coffee machine)\n"
    "7: trash bin at (9.00, 0.00, 1.00); adjacent: none\n"
    "Cluster 1: 3, 4\n"
    "Cluster 2: 5, 6\n"
    "Cluster 3: 7\n";

} // namespace

TEST_CASE("the description lists each object point with its position and labelled neighbours, then clusters") {
  const auto pts = kitchen();
  const adjacency_graph g(pts, 1.5);
  CHECK(describe(g, pts) == kitchen_text);
}

TEST_CASE("the description does not depend on the input order") {
  auto pts = kitchen();
  std::sort(pts.begin(), pts.end(), [](const ObjectPoint& a, const ObjectPoint& b) { return a.id < b.id; });
  int permutations = 0;
  do {
    const adjacency_graph g(pts, 1.5);
    CHECK(describe(g, pts) == kitchen_text);
    ++permutations;
  } while (std::next_permutation(pts.begin(), pts.end(),
                                 [](const ObjectPoint& a, const ObjectPoint& b) { return a.id < b.id; }));
  CHECK(permutations == 120);
}

TEST_CASE("header and cluster lines can be left out") {
  const auto pts = kitchen();
  const adjacency_graph g(pts, 1.5);
  const std::string lines = describe(g, pts, {.header = false, .clusters = false});
  CHECK(lines.rfind("3: shelf with lunch boxes at (2.00, 0.00, 4.00); adjacent: 4 (microwave)\n", 0) == 0);
  CHECK(lines.find("Cluster") == std::string::npos);
  CHECK(lines.find("adjacent.") == std::string::npos);
  CHECK(std::count(lines.begin(), lines.end(), '\n') == 5);
}

TEST_CASE("coordinates use the requested decimals, clamped to 0..6, and never print a negative zero") {
  const std::vector<ObjectPoint> pts{op(1, "cart", -0.001, -0.0, 0.004), op(2, "cone", -0.006, 2.5, 1.0 / 3.0)};
  const adjacency_graph g(pts, 0.5);
  const adjacency_description_options bare{.header = false, .clusters = false};
  CHECK(describe(g, pts, bare) ==
        "1: cart at (0.00, 0.00, 0.00); adjacent: none\n2: cone at (-0.01, 2.50, 0.33); adjacent: none\n");
  auto zero = bare;
  zero.decimals = -3;
  CHECK(describe(g, pts, zero) == "1: cart at (0, 0, 0); adjacent: none\n2: cone at (0, 2, 0); adjacent: none\n");
  auto many = bare;
  many.decimals = 12;
  CHECK(describe(g, pts, many).find("(-0.006000, 2.500000, 0.333333)") != std::string::npos);
}

TEST_CASE("labels stay on one line and missing labels read unnamed") {
  std::vector<ObjectPoint> pts{op(1, "fridge\nwith\tcoke", 0, 0, 0), op(2, "", 0.5, 0, 0), op(3, "basket", 1, 0, 0)};
  const adjacency_graph g(pts, 0.6);
  const std::vector<ObjectPoint> only_first(pts.begin(), pts.begin() + 1);
  const std::string text = describe(g, only_first, {.header = false, .clusters = false});
  CHECK(text ==
        "1: fridge with coke at (0.00, 0.00, 0.00); adjacent: 2 (unnamed)\n"
        "2: unnamed at (0.50, 0.00, 0.00); adjacent: 1 (fridge with coke), 3 (unnamed)\n"
        "3: unnamed at (1.00, 0.00, 0.00); adjacent: 2 (unnamed)\n");
  CHECK(describe(g, pts, {.header = false, .clusters = false}).find("3: basket at") != std::string::npos);
}

TEST_CASE("with duplicate ids the description uses the first point of an id") {
  const std::vector<ObjectPoint> pts{op(1, "sink", 0, 0, 0), op(1, "oven", 5, 0, 0)};
  const adjacency_graph g(pts, 1.0);
  CHECK(describe(g, pts, {.header = false}) == "1: sink at (0.00, 0.00, 0.00); adjacent: none\nCluster 1: 1\n");
}

TEST_CASE("the header names the metric, and an invalid threshold says nothing is adjacent") {
  const auto pts = kitchen();
  const adjacency_graph ground(pts, 0.75, {.metric = distance_metric::ground_plane});
  constexpr std::string_view ground_header =
      "Object points within 0.75 m of each other (ground-plane distance) are adjacent.\n";
  CHECK(describe(ground, pts).rfind(ground_header, 0) == 0);
  const adjacency_graph invalid(pts, std::numeric_limits<double>::quiet_NaN());
  const std::string text = describe(invalid, pts);
  CHECK(text.rfind("No object points are adjacent (no valid distance threshold).\n", 0) == 0);
  CHECK(text.find("3: shelf with lunch boxes at (2.00, 0.00, 4.00); adjacent: none\n") != std::string::npos);
  CHECK(text.find("Cluster 5: 7\n") != std::string::npos);
}

TEST_CASE("non-finite coordinates are printed as nan and inf") {
  const std::vector<ObjectPoint> pts{
      op(1, "lost", std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity(), 1)};
  const adjacency_graph g(pts, 1.0);
  CHECK(describe(g, pts, {.header = false, .clusters = false}) == "1: lost at (nan, -inf, 1.00); adjacent: none\n");
}

TEST_CASE("any point type is described through a label function") {
  struct crate {
    int id;
    Vec3 position;
  };
  const std::vector<crate> crates{{20, Vec3(0, 0, 0)}, {10, Vec3(0, 0, 0.5)}};
  const basic_adjacency_graph<crate> g(crates, 1.0);
  const std::map<point_id, std::string> names{{10, "red crate"}, {20, "blue crate"}};
  const auto label = [&](point_id id) { return names.find(id)->second; };
  CHECK(describe(g, label, {.header = false}) ==
        "10: red crate at (0.00, 0.00, 0.50); adjacent: 20 (blue crate)\n"
        "20: blue crate at (0.00, 0.00, 0.00); adjacent: 10 (red crate)\n"
        "Cluster 1: 10, 20\n");
}
