// Credentials: what `security init` writes, and every reason verify() refuses them for.
#include "credentials.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "saegt/core/error.hpp"
#include "saegt_test/temp_dir.hpp"

namespace saegt::security {
namespace {

namespace fs = std::filesystem;
using std::chrono::hours;
using Clock = std::chrono::system_clock;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The message verify() throws, or "" when it accepts.
std::string refusal(const Credentials& c, TimePoint now = Clock::now()) {
  try {
    verify(c, now);
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Credentials, InitMakesEveryIdentityWithItsGrants) {
  test::TempDir tmp("sec_init");
  const std::string dir = (tmp / "creds").string();
  InitOptions o;
  o.scouts = {"s1", "s2"};
  o.rovers = {"r1"};
  init(dir, o);
  const auto ids = identities(dir);
  ASSERT_EQ(ids.size(), 5u);
  EXPECT_EQ(ids.front().name, "sim");
  EXPECT_EQ(ids.back().name, "gs");
  for (const auto& id : ids) {
    EXPECT_EQ(refusal(credentials_of(dir, id.name)), "") << id.name;
    // dnQualifier ranks the GUID prefix (see GuidPrefixesSortByHowLateTheRoleJoins).
    EXPECT_TRUE(
        std::regex_match(subject_of(credentials_of(dir, id.name).certificate),
                         std::regex("dnQualifier=[0-9]+,CN=" + id.name + ",O=SAEGT mission")))
        << subject_of(credentials_of(dir, id.name).certificate);
  }
  EXPECT_EQ(fs::status(fs::path(dir) / "s1" / "key.pem").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(fs::status(fs::path(dir) / "private").permissions() & fs::perms::all,
            fs::perms::owner_all);
  // A scout writes only under its own id; the ground station writes nothing.
  const std::string s1 = slurp(fs::path(dir) / "s1" / "permissions.p7s");
  EXPECT_NE(s1.find("<topic>saegt/s1/safe_region</topic>"), std::string::npos);
  EXPECT_EQ(s1.find("saegt/s2/"), std::string::npos);
  EXPECT_NE(s1.find("<default>DENY</default>"), std::string::npos);
  const std::string gs = slurp(fs::path(dir) / "gs" / "permissions.p7s");
  EXPECT_EQ(gs.find("<publish>"), std::string::npos);
  EXPECT_NE(gs.find("<subscribe>"), std::string::npos);
  const std::string r1 = slurp(fs::path(dir) / "r1" / "permissions.p7s");
  EXPECT_EQ(r1.find("safe_region"), std::string::npos);
  const std::string gov = slurp(fs::path(dir) / "governance.p7s");
  EXPECT_NE(gov.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(gov.find("multipart/signed"), std::string::npos);
}

// The PKI-DH GUID prefixes sort ground station < rovers < scouts < sim (the late joiner sends the
// handshake request), for any agent ids, also after `issue` renews an identity.
TEST(Credentials, GuidPrefixesSortByHowLateTheRoleJoins) {
  test::TempDir tmp("sec_rank");
  const std::string dir = (tmp / "creds").string();
  InitOptions o;
  o.scouts = {"scout", "s1", "s2", "s3", "s4", "s5"};
  o.rovers = {"rover", "r1", "r2", "r3", "r4", "r5"};
  init(dir, o);
  issue(dir, "gs", Clock::now() - hours(1), Clock::now() + hours(24));
  std::map<Role, std::vector<std::string>> by_role;
  for (const Identity& id : identities(dir)) {
    const std::string p = guid_prefix_of(credentials_of(dir, id.name).certificate);
    ASSERT_EQ(p.size(), 17u) << p;
    EXPECT_GE(p.substr(0, 2), "80") << p;
    by_role[id.role].push_back(p);
  }
  const std::vector<Role> order{Role::kGroundStation, Role::kRover, Role::kScout, Role::kSim};
  for (std::size_t i = 0; i + 1 < order.size(); ++i) {
    const auto& lower = by_role[order[i]];
    const auto& higher = by_role[order[i + 1]];
    ASSERT_FALSE(lower.empty());
    ASSERT_FALSE(higher.empty());
    EXPECT_LT(*std::max_element(lower.begin(), lower.end()),
              *std::min_element(higher.begin(), higher.end()))
        << to_string(order[i]) << " vs " << to_string(order[i + 1]);
  }
}

TEST(Credentials, InitRefusesBadOptionsAndLeavesNothing) {
  test::TempDir tmp("sec_bad_init");
  const std::string dir = (tmp / "creds").string();
  InitOptions o;
  o.scouts = {"sim"};
  EXPECT_THROW(init(dir, o), core::ConfigError);
  o.scouts = {"a b"};
  EXPECT_THROW(init(dir, o), core::ConfigError);
  o.scouts = {"x"};
  o.rovers = {"x"};
  EXPECT_THROW(init(dir, o), core::ConfigError);
  o = {};
  o.days = 0;
  EXPECT_THROW(init(dir, o), core::ConfigError);
  EXPECT_FALSE(fs::exists(dir));
  init(dir, {});
  EXPECT_THROW(init(dir, {}), core::ConfigError);  // exists: --force needed
  InitOptions force;
  force.force = true;
  const std::string before = slurp(fs::path(dir) / "identity_ca.pem");
  init(dir, force);
  EXPECT_NE(slurp(fs::path(dir) / "identity_ca.pem"), before);  // new CAs
}

TEST(Credentials, VerifyNamesTheFileAndTheReason) {
  test::TempDir tmp("sec_verify");
  const std::string dir = (tmp / "creds").string();
  init(dir, {});
  const Credentials scout = credentials_of(dir, "scout");
  // Validity: one hour of slack before init, 365 days after.
  EXPECT_NE(refusal(scout, Clock::now() + hours(24 * 400)).find("expired on"), std::string::npos);
  EXPECT_NE(refusal(scout, Clock::now() - hours(2)).find("not yet valid"), std::string::npos);
  // An expired re-issue of the scout from the same CA.
  issue(dir, "scout", Clock::now() - hours(48), Clock::now() - hours(24));
  const std::string expired = refusal(scout);
  EXPECT_EQ(expired.rfind(scout.certificate + ": got a certificate that expired on", 0), 0u)
      << expired;
  issue(dir, "scout", Clock::now() - hours(1), Clock::now() + hours(24));
  EXPECT_EQ(refusal(scout), "");
  // Another CA's certificate.
  const std::string other = (tmp / "other").string();
  init(other, {});
  Credentials foreign = scout;
  foreign.certificate = credentials_of(other, "scout").certificate;
  foreign.private_key = credentials_of(other, "scout").private_key;
  EXPECT_NE(refusal(foreign).find("signed by another CA"), std::string::npos);
  // A key that is not the certificate's.
  Credentials mismatched = scout;
  mismatched.private_key = credentials_of(dir, "rover").private_key;
  EXPECT_NE(refusal(mismatched).find(mismatched.private_key + ": got a key that is not"),
            std::string::npos);
  // Someone else's permissions, and altered ones.
  Credentials swapped = scout;
  swapped.permissions = credentials_of(dir, "rover").permissions;
  EXPECT_NE(refusal(swapped).find("a grant for '" +
                                  subject_of(credentials_of(dir, "rover").certificate) + "'"),
            std::string::npos);
  const fs::path altered = tmp / "altered.p7s";
  std::string text = slurp(scout.permissions);
  text.replace(text.find("saegt/scout/map"), 15, "saegt/other/map");
  std::ofstream(altered) << text;
  Credentials tampered = scout;
  tampered.permissions = altered.string();
  EXPECT_NE(refusal(tampered).find("does not verify"), std::string::npos);
  // A governance signed by another permissions CA.
  Credentials other_gov = scout;
  other_gov.governance = credentials_of(other, "scout").governance;
  EXPECT_NE(refusal(other_gov).find(other_gov.governance), std::string::npos);
  // Missing files and files that are not what they should be.
  Credentials missing = scout;
  missing.permissions_ca = (tmp / "nope.pem").string();
  EXPECT_NE(refusal(missing).find("nope.pem: got no such file"), std::string::npos);
  Credentials garbage = scout;
  garbage.certificate = altered.string();
  EXPECT_NE(refusal(garbage).find("no PEM certificate"), std::string::npos);
  // A CA file that is an identity certificate.
  Credentials not_ca = scout;
  not_ca.identity_ca = credentials_of(dir, "rover").certificate;
  EXPECT_NE(refusal(not_ca).find("not a self-signed CA"), std::string::npos);
}

TEST(Credentials, IssueRefusesUnknownIdentities) {
  test::TempDir tmp("sec_issue");
  const std::string dir = (tmp / "creds").string();
  init(dir, {});
  EXPECT_THROW(issue(dir, "nobody", Clock::now(), Clock::now() + hours(1)), core::ConfigError);
  EXPECT_THROW(issue(dir, "scout", Clock::now(), Clock::now() - hours(1)), core::ConfigError);
  EXPECT_THROW(identities((tmp / "empty").string()), core::ConfigError);
}

}  // namespace
}  // namespace saegt::security
