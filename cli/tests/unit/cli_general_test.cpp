// The probekit program's contract: --help, --version, subcommand help, usage errors (exit 2,
// one line), failures ("probekit: error: <file>: <reason>"; exit 3 for a file that cannot be read).
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "probekit/runtime/core/version.h"

namespace probekit::cli {
namespace {

using test::line_count;
using test::run_probekit;

TEST(CliGeneral, HelpListsTheCommands) {
  const auto r = run_probekit({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sh"), std::string::npos) << r.out;
}

TEST(CliGeneral, VersionPrintsTheLibraryVersion) {
  const auto r = run_probekit({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find(std::string("probekit ") + probekit::version_string()), std::string::npos) << r.out;
}

TEST(CliGeneral, ShHelpListsProjectAndRender) {
  const auto r = run_probekit({"sh", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("project"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("render"), std::string::npos) << r.out;
  const auto project = run_probekit({"sh", "project", "--help"});
  EXPECT_EQ(project.exit_code, 0);
  EXPECT_NE(project.out.find("--window"), std::string::npos);
  EXPECT_NE(project.out.find("--json"), std::string::npos);
  const auto render = run_probekit({"sh", "render", "--help"});
  EXPECT_EQ(render.exit_code, 0);
  EXPECT_NE(render.out.find("--exposure"), std::string::npos);
  EXPECT_NE(render.out.find("--size"), std::string::npos);
}

void expect_usage_error(const std::vector<std::string>& args) {
  std::string joined;
  for (const auto& a : args) joined += a + " ";
  const auto r = run_probekit(args);
  EXPECT_EQ(r.exit_code, 2) << joined << "\n" << r.err;
  EXPECT_EQ(line_count(r.err), 1) << joined << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("probekit: usage: ", 0), 0u) << joined << "\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << joined;
}

TEST(CliGeneral, UsageErrorsExitTwoWithOneLine) {
  expect_usage_error({});
  expect_usage_error({"no-such-command"});
  expect_usage_error({"sh"});
  expect_usage_error({"sh", "project"});
  expect_usage_error({"sh", "project", "a.exr", "--window", "gauss"});
  expect_usage_error({"sh", "project", "a.exr", "--bogus"});
  expect_usage_error({"sh", "render", "a.exr"});                   // no -o
  expect_usage_error({"sh", "render", "a.exr", "-o", "out.jpg"});  // unsupported output
  expect_usage_error({"sh", "render", "a.exr", "-o", "o.png", "--size", "2"});
  expect_usage_error({"sh", "render", "a.exr", "-o", "o.png", "--exposure", "bright"});
}

TEST(CliGeneral, MissingFileExitsWithTheIoCodeNamingTheFile) {
  probekit::testing::ScratchDir dir("probekit-cli");
  const std::string missing = (dir / "missing.exr").string();
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"sh", "project", missing},
        std::vector<std::string>{"sh", "render", missing, "-o", (dir / "o.png").string()}}) {
    const auto r = run_probekit(args);
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_EQ(r.err.rfind("probekit: error: " + missing + ": ", 0), 0u) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
  }
}

}  // namespace
}  // namespace probekit::cli
