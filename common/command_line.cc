#include "common/command_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "models/store/shipped_data.h"

namespace radsearch {
namespace {

absl::Status PairError(const std::string& text, const char* what) {
  return absl::InvalidArgumentError(
      absl::StrCat("expected ", what, " as X,Y (for example 2,3), got '", text, "'"));
}

// A check that `text` is a finite number above 0 (`strict`) or at least 0.
CLI::Validator SignCheck(bool strict) {
  const char* bound = strict ? "> 0" : ">= 0";
  return CLI::Validator(
      [strict, bound](std::string& text) -> std::string {
        double v = 0.0;
        const bool number = absl::SimpleAtod(text, &v) && std::isfinite(v);
        if (number && (strict ? v > 0.0 : v >= 0.0)) return "";
        return absl::StrCat("must be a number ", bound, ", got '", text, "'");
      },
      strict ? "POSITIVE" : "NONNEGATIVE");
}

// Where `app`'s parse stopped because the deepest command given needs one of its own: "unknown
// command '<path> <word>' (commands: ...; see --help)" where a word after it names none, "a
// command is required (commands: ...; see --help)" where no word follows. Otherwise "".
std::string MissingCommand(CLI::App& app) {
  CLI::App* at = &app;
  std::string path;
  while (!at->get_subcommands().empty()) {
    at = at->get_subcommands().front();
    path += at->get_name() + " ";
  }
  if (at->get_require_subcommand_min() == 0) return "";
  std::vector<std::string> commands;
  for (const CLI::App* command : at->get_subcommands([](const CLI::App*) { return true; })) {
    commands.push_back(path + command->get_name());
  }
  const std::string list =
      absl::StrCat(" (commands: ", absl::StrJoin(commands, ", "), "; see --help)");
  // The first word left that is neither an option nor, by the look of it, an option's value.
  const std::vector<std::string> left = app.remaining(true);
  const auto option = [](const std::string& a) { return a.rfind('-', 0) == 0; };
  for (size_t i = 0; i < left.size(); ++i) {
    if (option(left[i])) continue;
    if (i > 0 && option(left[i - 1]) && left[i - 1].find('=') == std::string::npos) continue;
    return absl::StrCat("unknown command '", path, left[i], "'", list);
  }
  return absl::StrCat("a command is required", list);
}

}  // namespace

CLI::Validator Positive() { return SignCheck(true); }
CLI::Validator NonNegative() { return SignCheck(false); }

CLI::Option* AddSeedOption(CLI::App& app, std::uint64_t* seed, const std::string& help) {
  // CLI11 itself would take "-1" as 2^64 - 1.
  const CLI::Validator whole_seed(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        if (absl::SimpleAtoi(text, &v) && text.find('-') == std::string::npos) return "";
        return absl::StrCat("must be a seed, a whole number 0..",
                            std::numeric_limits<std::uint64_t>::max(), ", got '", text, "'");
      },
      "SEED");
  return app.add_option("--seed", *seed, help)->check(whole_seed);
}

absl::StatusOr<Point> ParsePoint(const std::string& text) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  Point p;
  if (parts.size() != 2 || !absl::SimpleAtod(absl::StripAsciiWhitespace(parts[0]), &p.x) ||
      !absl::SimpleAtod(absl::StripAsciiWhitespace(parts[1]), &p.y) || !std::isfinite(p.x) ||
      !std::isfinite(p.y)) {
    return PairError(text, "a position in metres");
  }
  return p;
}

absl::StatusOr<Cell> ParseCell(const std::string& text) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  Cell c;
  if (parts.size() != 2 || !absl::SimpleAtoi(absl::StripAsciiWhitespace(parts[0]), &c.x) ||
      !absl::SimpleAtoi(absl::StripAsciiWhitespace(parts[1]), &c.y)) {
    return PairError(text, "a grid node");
  }
  return c;
}

std::string ShippedLayoutDir() { return ShippedDataDir("layouts", RADSEARCH_LAYOUT_DIR); }

std::vector<std::string> ShippedLayouts(const std::string& layout_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(layout_dir, ec)) {
    if (entry.path().extension() == ".txt") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string LayoutHelp(const std::string& what) {
  // A tool's every layout option shares one read of the folder.
  static const std::string names = absl::StrJoin(ShippedLayouts(ShippedLayoutDir()), ", ");
  return absl::StrCat(what, ": a layout file, or a shipped layout's name (", names, ")");
}

absl::StatusOr<Area> LoadLayout(const std::string& spec, const std::string& layout_dir) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(spec, ec)) return Area::FromLayoutFile(spec);
  const std::string shipped = (std::filesystem::path(layout_dir) / (spec + ".txt")).string();
  if (spec.find('/') == std::string::npos && std::filesystem::is_regular_file(shipped, ec)) {
    return Area::FromLayoutFile(shipped);
  }
  return absl::NotFoundError(absl::StrCat("no layout file '", spec, "' (shipped layouts, in ",
                                          layout_dir, ": ",
                                          absl::StrJoin(ShippedLayouts(layout_dir), ", "), ")"));
}

absl::StatusOr<AreaAndStart> LoadAreaAndStart(const std::string& layout, const std::string& start,
                                              const std::string& layout_dir) {
  absl::StatusOr<Area> area = LoadLayout(layout, layout_dir);
  if (!area.ok()) return area.status();
  absl::StatusOr<Cell> node = ParseCell(start);
  if (!node.ok())
    return absl::InvalidArgumentError(absl::StrCat("--start: ", node.status().message()));
  if (!area->IsFree(*node)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--start ", start, " is ", area->InBounds(*node) ? "a wall node" : "off the area"));
  }
  return AreaAndStart{*std::move(area), *node};
}

void AddVersionFlag(CLI::App& app, const std::string& tool) {
  app.set_version_flag("--version", tool + " " + RADSEARCH_VERSION);
}

std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv, const char* tool) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version.
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string message = MissingCommand(app);
    // CLI11 checks for required options before it looks at the words left over, so a
    // misspelt --layuot would read as a missing --layout: the words left over come first.
    // (CLI11's own message for them lists them last to first.)
    const std::vector<std::string> left = app.remaining(true);
    if (message.empty() && !left.empty() &&
        (dynamic_cast<const CLI::ExtrasError*>(&e) ||
         dynamic_cast<const CLI::RequiredError*>(&e))) {
      message = absl::StrCat("unexpected arguments: ", absl::StrJoin(left, " "), " (see --help)");
    }
    if (message.empty()) message = absl::StrCat(e.what(), " (see --help)");
    std::fprintf(stderr, "%s: %s\n", tool, message.c_str());
    return 2;
  }
  return std::nullopt;
}

int RunToolMain(const char* tool, int (*tool_main)(int, char**), int argc, char** argv) {
  try {
    return tool_main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return 1;
  }
}

}  // namespace radsearch
