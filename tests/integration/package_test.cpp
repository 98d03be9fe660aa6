// The Debian package: `cpack -G DEB` from this build, `dpkg -i` on this machine, the installed
// executables run the installed default scenario from `/` as the package's `saegt` user, the
// units pass `systemd-analyze verify`, and `dpkg -r` then `dpkg -P` leave none of its files.
// Needs root (it installs into /usr); it refuses to touch a saegt package installed already.
#include "dds_support.hpp"

namespace saegt::test {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (!l.empty()) out.push_back(l);
  }
  return out;
}

TEST(Package, DebInstallsRunsAndRemovesCleanly) {
  if (::geteuid() != 0) GTEST_FAIL() << "needs root (dpkg -i into /usr)";
  if (run_command("/usr/bin/dpkg-query", {"-W", "-f=${Status}", "saegt"}).out.find("installed") !=
      std::string::npos) {
    GTEST_SKIP() << "a saegt package is installed on this machine: not replacing it";
  }
  const std::string dir = work_dir("package");
  const CommandResult pack = run_command(
      SAEGT_CPACK_COMMAND,
      {"-G", "DEB", "-B", dir, "--config", std::string(SAEGT_BUILD_DIR) + "/CPackConfig.cmake"});
  ASSERT_EQ(pack.status, 0) << pack.out << pack.err;
  const std::string deb = dir + "/saegt_" + SAEGT_PROJECT_VERSION + "_amd64.deb";
  ASSERT_TRUE(fs::exists(deb)) << pack.out;
  // Its control data: the shared libraries found by dpkg-shlibdeps, the conffiles, the scripts.
  const CommandResult info = run_command("/usr/bin/dpkg-deb", {"-I", deb});
  for (const char* dep :
       {"libfastrtps2.9", "libompl16", "libgdal32", "libsystemd0", "libssl3", "adduser"}) {
    EXPECT_NE(info.out.find(dep), std::string::npos) << dep << "\n" << info.out;
  }
  const CommandResult conffiles = run_command("/usr/bin/dpkg-deb", {"-I", deb, "conffiles"});
  EXPECT_EQ(conffiles.out, "/etc/saegt/saegt.env\n/etc/saegt/scenario.yaml\n");
  for (const char* script : {"postinst", "prerm", "postrm"}) {
    EXPECT_NE(info.out.find(script), std::string::npos) << script;
  }

  const CommandResult install = run_command("/usr/bin/dpkg", {"-i", deb});
  ASSERT_EQ(install.status, 0) << install.out << install.err;
  const std::vector<std::string> files =
      lines_of(run_command("/usr/bin/dpkg", {"-L", "saegt"}).out);
  EXPECT_GT(files.size(), 30u);
  // The user, the directories and their modes.
  EXPECT_EQ(run_command("/usr/bin/id", {"-u", "saegt"}).status, 0);
  EXPECT_EQ(fs::status("/etc/saegt").permissions() & fs::perms::all,
            fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  EXPECT_TRUE(fs::is_directory("/var/lib/saegt"));
  for (const std::string e : {"saegt", "saegt-sim", "saegt-scout", "saegt-rover", "saegt-gs"}) {
    const CommandResult v = run_command("/usr/bin/" + e, {"--version"});
    EXPECT_EQ(v.out.rfind(e + " " + SAEGT_PROJECT_VERSION, 0), 0u) << v.out;
  }
  // The units, as systemd reads them (man pages and binaries they name must exist).
  const CommandResult verify = run_command(
      "/usr/bin/systemd-analyze",
      {"verify", "/usr/lib/systemd/system/saegt-sim.service",
       "/usr/lib/systemd/system/saegt-scout.service", "/usr/lib/systemd/system/saegt-rover.service",
       "/usr/lib/systemd/system/saegt-gs-record.service", "/usr/lib/systemd/system/saegt.target"});
  EXPECT_EQ(verify.status, 0) << verify.out << verify.err;
  // From `/`, as the services' user: the installed mission, in one process and over DDS.
  const auto as_saegt = [&](const std::vector<std::string>& args) {
    std::vector<std::string> a{
        "-u", "SAEGT_DDS_PROFILE", "-C", "/", "/usr/sbin/runuser", "-u", "saegt",
        "--", "/usr/bin/saegt"};
    a.insert(a.end(), args.begin(), args.end());
    return run_command("/usr/bin/env", a);
  };
  const CommandResult mission = as_saegt({"mission", "--scenario", "/etc/saegt/scenario.yaml",
                                          "--out", "/var/lib/saegt/m", "--quiet"});
  EXPECT_EQ(mission.status, 0) << mission.out << mission.err;
  const CommandResult dem =
      as_saegt({"mission", "--scenario", "/usr/share/saegt/scenarios/crater_dem.yaml", "--out",
                "/var/lib/saegt/dem", "--quiet"});
  EXPECT_EQ(dem.status, 0) << dem.out << dem.err;
  const CommandResult launch =
      as_saegt({"launch", "--scenario", "/usr/share/saegt/scenarios/default.yaml", "--out",
                "/var/lib/saegt/l", "--quiet"});
  EXPECT_EQ(launch.status, 0) << launch.out << launch.err;
  EXPECT_EQ(read_json("/var/lib/saegt/l/metrics.json")["passed"], true);

  // Removal keeps the conffiles; purge takes them, the state directory and everything else.
  const CommandResult remove = run_command("/usr/bin/dpkg", {"-r", "saegt"});
  ASSERT_EQ(remove.status, 0) << remove.out << remove.err;
  EXPECT_TRUE(fs::exists("/etc/saegt/saegt.env"));
  EXPECT_FALSE(fs::exists("/usr/bin/saegt"));
  const CommandResult purge = run_command("/usr/bin/dpkg", {"-P", "saegt"});
  ASSERT_EQ(purge.status, 0) << purge.out << purge.err;
  for (const std::string& f : files) {
    EXPECT_TRUE(!fs::exists(f) || fs::is_directory(f)) << f << " is left";
  }
  EXPECT_FALSE(fs::exists("/etc/saegt"));
  EXPECT_FALSE(fs::exists("/var/lib/saegt"));
  EXPECT_NE(run_command("/usr/bin/dpkg-query", {"-W", "saegt"}).status, 0);
}

}  // namespace
}  // namespace saegt::test
