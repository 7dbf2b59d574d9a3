// Runs the built bimanual-eval program over the example scenes: the exact planner succeeds on every scene-task
// with the optimal Op.; the JSON form says the same; bad input exits 2.
// The program is found next to this suite: <build>/tests/bimanual_tests_tools -> <build>/tools/bimanual-eval.
#include <nlohmann/json.hpp>

#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

fs::path eval_tool() { return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "tools" / "bimanual-eval"; }
fs::path scenes_dir() { return fs::path(BIMANUAL_SOURCE_DIR) / "examples" / "scenes"; }

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct scratch {
  fs::path dir;
  scratch() {
    static int made = 0;
    dir = fs::temp_directory_path() / ("bimanual_eval_cli_" + std::to_string(::getpid()) + "_" + std::to_string(made++));
    fs::create_directories(dir);
  }
  ~scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  scratch(const scratch&) = delete;
  scratch& operator=(const scratch&) = delete;
};

struct Run {
  int status = -1;
  std::string out;
  std::string err;
};

Run run(const std::string& args) {
  scratch tmp;
  const fs::path out = tmp.dir / "stdout", err = tmp.dir / "stderr";
  const std::string cmd =
      quoted(eval_tool().string()) + " " + args + " >" + quoted(out.string()) + " 2>" + quoted(err.string());
  const int raw = std::system(cmd.c_str());
  Run r;
  r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

} // namespace

TEST_CASE("bimanual-eval is built next to the test suite") {
  INFO("expected the program at " << eval_tool().string());
  CHECK(fs::is_regular_file(eval_tool()));
}

TEST_CASE("bimanual-eval prints Table I with 100% success for the exact planner") {
  REQUIRE(fs::is_regular_file(eval_tool()));
  const Run r = run("--scenes " + quoted(scenes_dir().string()));
  INFO(r.out << r.err);
  CHECK(r.status == 0);
  CHECK(contains(r.out, "Scene-Task"));
  CHECK(contains(r.out, "Succ."));
  CHECK(contains(r.out, "Optimal Op."));
  CHECK(contains(r.out, "Convenience Store / heat a lunch box"));
  CHECK(contains(r.out, "Outdoor Yard / throw away a trash"));
  CHECK(contains(r.out, "Average"));
  CHECK(contains(r.out, "100.00%"));
  CHECK(!contains(r.out, "Failures"));
  CHECK(contains(r.err, "skipping")); // scenes without world truth are noted
}

TEST_CASE("bimanual-eval --json reports every trial, the mean Op. and the optimal Op. per task") {
  const Run r = run("--scenes " + quoted(scenes_dir().string()) + " --trials 2 --json");
  REQUIRE(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j.at("format") == "bimanual-eval/1");
  CHECK(j.at("planner") == "exact");
  CHECK(j.at("trials") == 2);
  const auto& rows = j.at("rows");
  CHECK(rows.size() >= 12);
  double optimal_sum = 0.0;
  for (const auto& row : rows) {
    INFO(row.dump());
    CHECK(row.at("trials") == 2);
    CHECK(row.at("successes") == 2);
    CHECK(row.at("success_rate") == 1.0);
    REQUIRE(row.at("optimal_op").is_number_unsigned());
    CHECK(row.at("op_mean").get<double>() == doctest::Approx(row.at("optimal_op").get<double>()));
    CHECK(row.at("failures").empty());
    optimal_sum += row.at("optimal_op").get<double>();
  }
  const auto& avg = j.at("average");
  CHECK(avg.at("success_rate") == 1.0);
  CHECK(avg.at("trials") == 2 * rows.size());
  CHECK(avg.at("op_mean").get<double>() == doctest::Approx(optimal_sum / static_cast<double>(rows.size())));
  CHECK(avg.at("optimal_op_mean").get<double>() == doctest::Approx(optimal_sum / static_cast<double>(rows.size())));
}

TEST_CASE("bimanual-eval counts a planner's failures: a task with no plan is a failed trial") {
  scratch tmp;
  fs::copy_file(fs::path(BIMANUAL_SOURCE_DIR) / "tests" / "data" / "search" / "out_of_reach.json", tmp.dir / "out_of_reach.json");
  const Run r = run("--scenes " + quoted(tmp.dir.string()) + " --json");
  CHECK(r.status == 1);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j.at("rows").size() == 4);
  CHECK(j.at("average").at("successes") == 0);
  CHECK(j.at("rows")[0].at("failures").size() == 1);
  CHECK(contains(j.at("rows")[0].at("failures")[0].at("reason").get<std::string>(), "no plan"));
  CHECK(j.at("rows")[0].at("optimal_op").is_null());
}

TEST_CASE("bimanual-eval rejects bad input and exits 2") {
  scratch tmp;
  CHECK(run("--scenes " + quoted((tmp.dir / "nothing_here").string())).status == 2);
  CHECK(run("--scenes " + quoted(tmp.dir.string())).status == 2); // a folder without scenes with tasks
  std::ofstream(tmp.dir / "broken.json") << "{ not json";
  const Run broken = run("--scenes " + quoted(tmp.dir.string()));
  CHECK(broken.status == 2);
  CHECK(contains(broken.err, "broken.json"));
  CHECK(run("--scenes " + quoted(scenes_dir().string()) + " --trials 0").status == 2);
  CHECK(run("--scenes " + quoted(scenes_dir().string()) + " --planner nonsense").status == 2);
  CHECK(run("").status == 2);
  CHECK(run("--help").status == 0);
}
