#include "common/command_line.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace radsearch {
namespace {

TEST(LabArgsTest, ParsesPoints) {
  absl::StatusOr<Point> p = ParsePoint("-0.3,4");
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p->x, -0.3);
  EXPECT_DOUBLE_EQ(p->y, 4.0);
  EXPECT_TRUE(ParsePoint(" 1.5 , 2 ").ok());
  for (const char* bad : {"", "1", "1,2,3", "a,b", "1,", "nan,1", "inf,2"}) {
    EXPECT_FALSE(ParsePoint(bad).ok()) << bad;
  }
}

TEST(LabArgsTest, ParsesCells) {
  absl::StatusOr<Cell> c = ParseCell("3,-1");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c, (Cell{3, -1}));
  EXPECT_FALSE(ParseCell("1.5,2").ok());
  EXPECT_FALSE(ParseCell("x").ok());
}

TEST(LabArgsTest, LoadsShippedLayoutsByNameOrPath) {
  EXPECT_TRUE(LoadLayout("one-wall", RADSEARCH_LAYOUT_DIR).ok());
  EXPECT_TRUE(LoadLayout(RADSEARCH_LAYOUT_DIR "/trap2.txt", RADSEARCH_LAYOUT_DIR).ok());
  absl::StatusOr<Area> missing = LoadLayout("nowhere", RADSEARCH_LAYOUT_DIR);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("one-wall"), std::string::npos);
  EXPECT_NE(missing.status().message().find(RADSEARCH_LAYOUT_DIR), std::string::npos);
  const std::vector<std::string> names = ShippedLayouts(RADSEARCH_LAYOUT_DIR);
  EXPECT_EQ(names.size(), 8u);
  // A build tree's tools read the source tree's layouts.
  EXPECT_EQ(ShippedLayoutDir(), RADSEARCH_LAYOUT_DIR);
}

TEST(LabArgsTest, AnAreaAndStartNeedTheStartOnAFreeNode) {
  absl::StatusOr<AreaAndStart> a = LoadAreaAndStart("one-wall", "0,2", RADSEARCH_LAYOUT_DIR);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->start, (Cell{0, 2}));
  EXPECT_FALSE(a->area.IsFree({5, 0}));
  const std::pair<const char*, const char*> bad[] = {{"5,0", "--start 5,0 is a wall node"},
                                                     {"10,0", "--start 10,0 is off the area"},
                                                     {"1.5,0", "--start: "}};
  for (const auto& [start, error] : bad) {
    absl::StatusOr<AreaAndStart> r = LoadAreaAndStart("one-wall", start, RADSEARCH_LAYOUT_DIR);
    ASSERT_TRUE(absl::IsInvalidArgument(r.status())) << start << ": " << r.status();
    EXPECT_EQ(r.status().message().rfind(error, 0), 0u) << r.status();
  }
  EXPECT_FALSE(LoadAreaAndStart("nowhere", "0,0", RADSEARCH_LAYOUT_DIR).ok());
}

TEST(LabArgsTest, LayoutHelpNamesEveryShippedLayout) {
  const std::string help = LayoutHelp("the area");
  EXPECT_EQ(help.rfind("the area: a layout file, or a shipped layout's name (", 0), 0u) << help;
  for (const std::string& name : ShippedLayouts(ShippedLayoutDir())) {
    EXPECT_NE(help.find(name), std::string::npos) << name << " missing from: " << help;
  }
}

TEST(LabArgsTest, VersionFlagPrintsTheToolAndTheProjectVersion) {
  CLI::App app;
  AddVersionFlag(app, "radsearch-x");
  const char* argv[] = {"radsearch-x", "--version"};
  ::testing::internal::CaptureStdout();
  const std::optional<int> done = ParseCommandLine(app, 2, const_cast<char**>(argv), "radsearch-x");
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(done, 0);
  EXPECT_EQ(out, std::string("radsearch-x ") + RADSEARCH_VERSION + "\n");
  EXPECT_STRNE(RADSEARCH_VERSION, "");
}

// What ParseCommandLine prints to stderr, and returns, for `args` on a tool with commands
// `search` and `models list`, each required.
std::pair<std::optional<int>, std::string> ParseCommands(std::vector<const char*> args) {
  CLI::App app;
  app.require_subcommand(1);
  app.add_subcommand("search", "search");
  CLI::App* models = app.add_subcommand("models", "models");
  models->require_subcommand(1);
  models->add_subcommand("list", "list");
  args.insert(args.begin(), "radsearch-x");
  ::testing::internal::CaptureStderr();
  const std::optional<int> done = ParseCommandLine(app, static_cast<int>(args.size()),
                                                   const_cast<char**>(args.data()), "radsearch-x");
  return {done, ::testing::internal::GetCapturedStderr()};
}

TEST(LabArgsTest, AMissingOrUnknownCommandIsNamedWithTheCommandsThereAre) {
  auto [done, err] = ParseCommands({"bogus"});
  EXPECT_EQ(done, 2);
  EXPECT_EQ(err, "radsearch-x: unknown command 'bogus' (commands: search, models; see --help)\n");
  // Not the value of an option the tool does not know there.
  std::tie(done, err) = ParseCommands({"--server", "h:1", "bogus"});
  EXPECT_EQ(err, "radsearch-x: unknown command 'bogus' (commands: search, models; see --help)\n");
  std::tie(done, err) = ParseCommands({"--server", "h:1"});
  EXPECT_EQ(err, "radsearch-x: a command is required (commands: search, models; see --help)\n");
  std::tie(done, err) = ParseCommands({"models", "lsit"});
  EXPECT_EQ(done, 2);
  EXPECT_EQ(err,
            "radsearch-x: unknown command 'models lsit' (commands: models list; see --help)\n");
  std::tie(done, err) = ParseCommands({});
  EXPECT_EQ(done, 2);
  EXPECT_EQ(err, "radsearch-x: a command is required (commands: search, models; see --help)\n");
  std::tie(done, err) = ParseCommands({"models", "--json"});
  EXPECT_EQ(done, 2);
  EXPECT_EQ(err, "radsearch-x: a command is required (commands: models list; see --help)\n");
  std::tie(done, err) = ParseCommands({"models", "list"});
  EXPECT_EQ(done, std::nullopt) << err;
}

TEST(LabArgsTest, ArgumentsNoCommandTakesAreNamedInTheirOrder) {
  auto [done, err] = ParseCommands({"search", "--bogus", "1", "two"});
  EXPECT_EQ(done, 2);
  EXPECT_EQ(err, "radsearch-x: unexpected arguments: --bogus 1 two (see --help)\n");
}

// A misspelt option is named as such, not taken for the required option it was meant to be.
TEST(LabArgsTest, AMisspeltOptionIsNamedBeforeTheRequiredOneItMissed) {
  CLI::App app;
  std::string layout;
  app.add_option("--layout", layout, "layout")->required();
  const char* argv[] = {"radsearch-x", "--layuot", "empty"};
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ParseCommandLine(app, 3, const_cast<char**>(argv), "radsearch-x"), 2);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "radsearch-x: unexpected arguments: --layuot empty (see --help)\n");

  // With nothing left over, the missing option is the error.
  CLI::App bare;
  bare.add_option("--layout", layout, "layout")->required();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ParseCommandLine(bare, 1, const_cast<char**>(argv), "radsearch-x"), 2);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("--layout is required"),
            std::string::npos);
}

// What a check reports for `text` on an option `--x` of a parsed command line ("" = accepted).
std::string CheckError(const CLI::Validator& check, const std::string& text) {
  CLI::App app;
  double value = 0.0;
  app.add_option("--x", value)->check(check);
  try {
    app.parse(std::vector<std::string>{text, "--x"});  // parse() takes the arguments reversed.
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(LabArgsTest, PositiveTakesNumbersAboveZeroAndSaysWhy) {
  for (const char* good : {"2.5", "7", "1e-9"}) EXPECT_EQ(CheckError(Positive(), good), "") << good;
  for (const char* bad : {"0", "-3", "nan", "inf", "abc", "1x"}) {
    const std::string error = CheckError(Positive(), bad);
    EXPECT_NE(error.find("must be a number > 0, got '" + std::string(bad) + "'"), std::string::npos)
        << error;
    // Not the limits of double, which CLI::PositiveNumber prints.
    EXPECT_EQ(error.find("1797693"), std::string::npos) << error;
  }
}

TEST(LabArgsTest, NonNegativeAlsoTakesZero) {
  for (const char* good : {"0", "0.0", "3"}) {
    EXPECT_EQ(CheckError(NonNegative(), good), "") << good;
  }
  for (const char* bad : {"-0.5", "nan", "-1e3"}) {
    EXPECT_NE(CheckError(NonNegative(), bad).find("must be a number >= 0"), std::string::npos)
        << bad;
  }
}

// A seed is any of 0..2^64-1; "-1" is refused rather than taken as 2^64-1.
TEST(LabArgsTest, ASeedOptionTakesEveryUnsignedSeedAndNoNegativeOne) {
  auto parse = [](const char* value, std::uint64_t* seed) {
    CLI::App app;
    AddSeedOption(app, seed, "seeds it");
    const char* argv[] = {"radsearch-x", "--seed", value};
    ::testing::internal::CaptureStderr();
    const std::optional<int> done =
        ParseCommandLine(app, 3, const_cast<char**>(argv), "radsearch-x");
    return std::make_pair(done, ::testing::internal::GetCapturedStderr());
  };
  std::uint64_t seed = 7;
  EXPECT_EQ(parse("0", &seed).first, std::nullopt);
  EXPECT_EQ(seed, 0u);
  EXPECT_EQ(parse("18446744073709551615", &seed).first, std::nullopt);
  EXPECT_EQ(seed, 18446744073709551615u);
  for (const char* bad : {"-1", "-0.5", "1.5", "abc", "18446744073709551616"}) {
    seed = 7;
    const auto [done, err] = parse(bad, &seed);
    EXPECT_EQ(done, 2) << bad;
    EXPECT_NE(err.find("--seed"), std::string::npos) << bad << ": " << err;
    EXPECT_EQ(seed, 7u) << bad;
  }
  EXPECT_NE(parse("-1", &seed).second.find("0..18446744073709551615"), std::string::npos)
      << parse("-1", &seed).second;
}

}  // namespace
}  // namespace radsearch
