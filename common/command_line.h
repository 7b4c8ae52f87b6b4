// Argument parsing shared by the radsearch command-line tools.
#ifndef RADSEARCH_COMMON_COMMAND_LINE_H_
#define RADSEARCH_COMMON_COMMAND_LINE_H_

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/sim/area.h"
#include "models/sim/geometry.h"

namespace radsearch {

// "X,Y" with real coordinates (negative allowed, e.g. "-0.3,4").
absl::StatusOr<Point> ParsePoint(const std::string& text);

// "X,Y" with integer node coordinates.
absl::StatusOr<Cell> ParseCell(const std::string& text);

// The names of the layouts shipped in `layout_dir` (file stems of *.txt), sorted.
std::vector<std::string> ShippedLayouts(const std::string& layout_dir);

// The shipped layouts' folder: an installed copy (see ShippedDataDir), else the source
// tree's models/layouts.
std::string ShippedLayoutDir();

// The --help text of a layout option: "<what>: a layout file, or a shipped layout's name
// (empty, one-wall, ...)", the names read from ShippedLayoutDir() once per process.
std::string LayoutHelp(const std::string& what);

// Loads `spec` as a layout file path, or else as the name of a shipped layout in
// `layout_dir` ("one-wall" for <layout_dir>/one-wall.txt). Errors list the shipped names.
absl::StatusOr<Area> LoadLayout(const std::string& spec, const std::string& layout_dir);

// A search's area and start node, from the --layout and --start texts.
struct AreaAndStart {
  Area area;
  Cell start;
};
// LoadLayout(layout, layout_dir) and ParseCell(start), with the start on a free node;
// errors name --start.
absl::StatusOr<AreaAndStart> LoadAreaAndStart(const std::string& layout, const std::string& start,
                                              const std::string& layout_dir);

// Option checks for a number > 0 and >= 0 whose error says so ("must be a number > 0, got
// '-3'"); CLI::PositiveNumber and CLI::NonNegativeNumber print the limits of double instead.
// They show as POSITIVE and NONNEGATIVE in --help.
CLI::Validator Positive();
CLI::Validator NonNegative();

// Adds `--seed` into `seed`: any whole number 0..2^64-1, and a usage error for anything
// else, "-1" included.
CLI::Option* AddSeedOption(CLI::App& app, std::uint64_t* seed, const std::string& help);

// Adds --version to `app`, printing "<tool> RADSEARCH_VERSION" (the CMake project's version,
// a compile definition of every target).
void AddVersionFlag(CLI::App& app, const std::string& tool);

// Parses the command line. Returns nullopt when the tool should go on, otherwise its exit
// code: 0 after --help or --version, 2 after a one-line error naming `tool`.
std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv, const char* tool);

// Runs a tool's main, turning an escaping exception into a one-line error and exit code 1,
// so that no input makes a tool crash.
int RunToolMain(const char* tool, int (*tool_main)(int, char**), int argc, char** argv);

}  // namespace radsearch

#endif  // RADSEARCH_COMMON_COMMAND_LINE_H_
