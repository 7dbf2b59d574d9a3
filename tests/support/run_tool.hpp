#pragma once
/// @file
/// Running the built command-line programs from a test suite: the program is found next to the suite
/// (`<build>/tests/<suite>` -> `<build>/tools/<name>`), run through the shell with every argument quoted,
/// bounded by coreutils' `timeout` when it is installed, and its standard output, standard error and exit
/// status are captured. `scratch_dir` is a fresh folder removed at the end of the test; `read_whole_file`,
/// `write_whole_file` and `non_empty_lines` read and write what the programs use and give.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace bimanual::test {

/// The built program `name`: `<build>/tools/<name>`, the suite being `<build>/tests/<suite>`.
[[nodiscard]] inline std::filesystem::path built_tool(std::string_view name) {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path() / "tools" / std::string(name);
}

/// `s` quoted for the POSIX shell ('...', with each ' written as '\'').
[[nodiscard]] inline std::string shell_quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// The whole content of `p` (empty when it cannot be read).
[[nodiscard]] inline std::string read_whole_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Writes `text` to `p`, replacing it.
inline void write_whole_file(const std::filesystem::path& p, std::string_view text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

/// A fresh folder under the temporary directory, removed with everything in it at the end of its scope.
class scratch_dir {
 public:
  /// Creates `<tmp>/bimanual_<tag>_<pid>_<n>`.
  explicit scratch_dir(std::string_view tag = "test") {
    static int made = 0;
    dir_ = std::filesystem::temp_directory_path() /
           ("bimanual_" + std::string(tag) + "_" + std::to_string(::getpid()) + "_" + std::to_string(made++));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~scratch_dir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  scratch_dir(const scratch_dir&) = delete;
  scratch_dir& operator=(const scratch_dir&) = delete;

  /// The folder.
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return dir_; }
  /// The path of `name` inside the folder.
  [[nodiscard]] std::filesystem::path file(std::string_view name) const { return dir_ / std::string(name); }

 private:
  std::filesystem::path dir_;
};

/// What one run of a program gave.
struct tool_run {
  int status = -1;  ///< the exit status; -1 when the program did not exit normally (a signal, or not run)
  std::string out;  ///< standard output
  std::string err;  ///< standard error
  std::string command; ///< the shell command run, for messages
};

/// The longest a program may run before `run_tool` stops it (a guard against hangs, not a measurement).
inline constexpr int tool_time_limit_seconds = 300;

/// Runs the built program `name` with `args` (each quoted for the shell) and captures what it gave.
[[nodiscard]] inline tool_run run_tool(std::string_view name, const std::vector<std::string>& args) {
  scratch_dir tmp("run_tool");
  const std::filesystem::path out = tmp.file("stdout"), err = tmp.file("stderr");
  std::string cmd;
  std::error_code ec;
  if (std::filesystem::exists("/usr/bin/timeout", ec))
    cmd = "/usr/bin/timeout -k 5 " + std::to_string(tool_time_limit_seconds) + " ";
  cmd += shell_quoted(built_tool(name).string());
  for (const std::string& a : args) cmd += " " + shell_quoted(a);
  tool_run r;
  r.command = cmd;
  cmd += " <" + shell_quoted("/dev/null") + " >" + shell_quoted(out.string()) + " 2>" + shell_quoted(err.string());
  const int raw = std::system(cmd.c_str());
  r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  r.out = read_whole_file(out);
  r.err = read_whole_file(err);
  return r;
}

/// The lines of `text` that are not empty, in order (a program's output read line by line).
[[nodiscard]] inline std::vector<std::string> non_empty_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

/// True when `s` contains `part`.
[[nodiscard]] inline bool contains(std::string_view s, std::string_view part) noexcept {
  return s.find(part) != std::string_view::npos;
}

} // namespace bimanual::test
