// An installed tree is relocatable: `cmake --install` into a prefix, move the prefix, and from `/`
// the installed executables run the installed default scenario, in process and over DDS, with
// data found relative to themselves (no source or build path compiled in).
#include "dds_support.hpp"

namespace saegt::test {
namespace {

TEST(Dds, InstalledTreeRunsAnywhere) {
  const std::string dir = work_dir("install");
  const fs::path staged = fs::path(dir) / "staged", moved = fs::path(dir) / "moved";
  const CommandResult install =
      run_command(SAEGT_CMAKE_COMMAND, {"--install", SAEGT_BUILD_DIR, "--prefix", staged.string()});
  ASSERT_EQ(install.status, 0) << install.out << install.err;
  fs::rename(staged, moved);
  const std::vector<std::string> executables{"saegt", "saegt-sim", "saegt-scout", "saegt-rover",
                                             "saegt-gs"};
  for (const std::string& e : executables) {
    const fs::path exe = moved / "bin" / e;
    ASSERT_TRUE(fs::exists(exe)) << exe;
    // Nothing points back to the checkout or the build tree.
    const std::string bytes = file_bytes(exe.string());
    EXPECT_EQ(bytes.find(SAEGT_SOURCE_DIR), std::string::npos) << e;
    EXPECT_EQ(bytes.find(SAEGT_BUILD_DIR), std::string::npos) << e;
    // --version: the project's version (plus git describe when built from git).
    const CommandResult v = run_command(exe.string(), {"--version"});
    EXPECT_EQ(v.status, 0) << e;
    EXPECT_EQ(v.out.rfind(e + " " + SAEGT_PROJECT_VERSION, 0), 0u) << v.out;
  }
  // Man pages, completion, the systemd units with this prefix's paths, sysusers.d and
  // tmpfiles.d entries, the settings (in <prefix>/etc/saegt for a prefix other than /usr).
  for (const std::string& e : executables) {
    EXPECT_TRUE(fs::exists(moved / "share/man/man1" / (e + ".1"))) << e;
  }
  EXPECT_TRUE(fs::exists(moved / "share/bash-completion/completions/saegt"));
  EXPECT_TRUE(fs::exists(moved / "share/bash-completion/completions/saegt-gs"));
  EXPECT_TRUE(fs::exists(moved / "lib/sysusers.d/saegt.conf"));
  EXPECT_TRUE(fs::exists(moved / "etc/saegt/saegt.env"));
  EXPECT_TRUE(fs::exists(moved / "etc/saegt/scenario.yaml"));
  for (const char* unit : {"saegt-sim.service", "saegt-scout.service", "saegt-rover.service",
                           "saegt-gs-record.service", "saegt.target"}) {
    EXPECT_TRUE(fs::exists(moved / "lib/systemd/system" / unit)) << unit;
  }
  const std::string sim_unit =
      file_bytes((moved / "lib/systemd/system/saegt-sim.service").string());
  EXPECT_NE(sim_unit.find("ExecStart=" + staged.string() + "/bin/saegt-sim --scenario " +
                          staged.string() + "/etc/saegt/scenario.yaml"),
            std::string::npos)
      << sim_unit;
  EXPECT_NE(sim_unit.find("Type=notify"), std::string::npos);
  EXPECT_EQ(sim_unit.find("@SAEGT_"), std::string::npos) << sim_unit;  // every path filled in
  EXPECT_EQ(file_bytes((moved / "lib/tmpfiles.d/saegt.conf").string()).find("@SAEGT_"),
            std::string::npos);
  const std::string scenario = (moved / "share/saegt/scenarios/default.yaml").string();
  ASSERT_TRUE(fs::exists(moved / "share/saegt/dds/loopback.xml"));
  ASSERT_TRUE(fs::exists(moved / "share/doc/saegt/README.md"));
  // From `/`, without the test's profile variable: the installed profile must be found.
  const auto run = [&](const std::vector<std::string>& args) {
    std::vector<std::string> a{"-u", "SAEGT_DDS_PROFILE", "-C", "/",
                               (moved / "bin/saegt").string()};
    a.insert(a.end(), args.begin(), args.end());
    return run_command("/usr/bin/env", a);
  };
  const CommandResult mission =
      run({"mission", "--scenario", scenario, "--out", dir + "/m", "--quiet"});
  EXPECT_EQ(mission.status, 0) << mission.out << mission.err;
  EXPECT_EQ(read_json(dir + "/m/metrics.json")["passed"], true);
  // The DEM scenario: GDAL's module is found relative to the moved executable.
  ASSERT_TRUE(fs::exists(moved / "lib/saegt/libsaegt_dem.so"));
  const CommandResult dem =
      run({"mission", "--scenario", (moved / "share/saegt/scenarios/crater_dem.yaml").string(),
           "--out", dir + "/dem", "--quiet"});
  EXPECT_EQ(dem.status, 0) << dem.out << dem.err;
  const CommandResult launch =
      run({"launch", "--scenario", scenario, "--out", dir + "/l", "--quiet"});
  EXPECT_EQ(launch.status, 0) << launch.out << launch.err;
  EXPECT_EQ(read_json(dir + "/l/metrics.json")["passed"], true);
  // A data directory that lacks the profile is named in the one-line error.
  const CommandResult bad = run_command(
      "/usr/bin/env", {"-u", "SAEGT_DDS_PROFILE", "SAEGT_DATA_DIR=" + dir + "/nowhere",
                       (moved / "bin/saegt-gs").string(), "list", "--wait", "0.1", "--insecure"});
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find(dir + "/nowhere/dds/loopback.xml"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace saegt::test
