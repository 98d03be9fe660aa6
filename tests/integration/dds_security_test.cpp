// DDS Security: only authenticated participants take part, only the scout's identity certifies,
// the ground station only reads, bad credentials stop a process before it starts, and a secure
// mission is the same mission with nothing readable on the wire.
#include <sys/stat.h>
#include <unistd.h>
#include <cstring>

#include "credentials.hpp"
#include "dds_support.hpp"
#include "saegt/core/error.hpp"

namespace saegt::test {
namespace {

security::Credentials creds(const std::string& sec, const std::string& identity) {
  return security::credentials_of(sec, identity);
}

transport::ParticipantOptions secure_options(const std::string& name,
                                             const security::Credentials& c) {
  transport::ParticipantOptions o = transport::ParticipantOptions::named(name);
  o.security = c;
  return o;
}

// Creates a writer of T on `topic` and drops it (for the refusals: it throws).
template <typename T>
void create_writer(transport::Participant& p, const std::string& topic, Role role) {
  transport::Writer<T> w(p, topic, role);
}

// A secure default mission whose scout lingers: the sim finishes, the scout keeps serving the
// final certificate to late joiners.
struct LingeringMission {
  explicit LingeringMission(const std::string& dir, const std::string& sec, int linger_s = 60)
      : scout(bin("saegt-scout"),
              {"--scenario", kScenario, "--linger", std::to_string(linger_s), "--security", sec},
              dir + "/scout.log"),
        sim(bin("saegt-sim"), {"--scenario", kScenario, "--out", dir, "--security", sec},
            dir + "/sim.log") {
    const auto code = sim.wait(milliseconds(60000));
    EXPECT_EQ(code.value_or(-1), 0) << sim.log();
    EXPECT_TRUE(scout.running()) << scout.log();
    final_epoch = read_json(dir + "/metrics.json")["time_steps"].get<std::uint64_t>();
  }
  Process scout, sim;
  std::uint64_t final_epoch = 0;
};

// The newest certificate a participant reads (its keyframe and deltas rebuilt: the final one of
// a lingering mission is its last keyframe or a delta against it), once `done` holds for it or
// `ms` passed; nullopt when it read none.
std::optional<msg::SafeRegion> read_certificate(
    transport::Participant& p, milliseconds ms,
    const std::function<bool(const msg::SafeRegion&)>& done = [](const msg::SafeRegion&) {
      return true;
    }) {
  transport::CertificateFeed feed(p, "scout", nullptr);
  std::optional<msg::SafeRegion> newest;
  std::vector<std::string> refused;
  const transport::AcceptRegion keep = [&](const msg::SafeRegion& m) {
    if (!newest || m.header().seq() > newest->header().seq()) newest = m;
    return true;
  };
  eventually(
      [&] {
        feed.take(keep, refused);
        return newest && done(*newest);
      },
      ms);
  return newest;
}

// A consistent forgery: the whole grid certified, CRC correct, seq past the genuine ones.
msg::SafeRegion whole_grid_forgery(const scenario::Scenario& s, std::uint64_t seq) {
  msg::SafeRegion m = fake_certificate(s, seq);
  m.polygons({whole_grid_polygon(core::Grid(s.grid))});
  transport::seal(m);
  return m;
}

// Whether `w` matches a reader at some point within `ms` (polled every 20 ms).
template <typename T>
bool ever_matched(transport::Writer<T>& w, milliseconds ms) {
  return eventually([&] { return w.matched() > 0; }, ms);
}

// An unauthenticated participant (no credentials, the plain profile, as any DDS tool without
// the mission's credentials) reads nothing of a secure mission and its writers match nobody,
// while the ground-station identity reads the current certificate of the same mission at once.
TEST(Dds, SecureMissionShutsOutUnauthenticatedParticipants) {
  const std::string dir = work_dir("sec_unauth");
  const std::string sec = make_credentials(dir);
  LingeringMission mission(dir, sec);
  const scenario::Scenario s = scenario::load_scenario(kScenario);

  // Positive control first: the ground station's identity, a late joiner (handshake included).
  const auto t0 = Clock::now();
  {
    transport::Participant gs(secure_options("late-gs", creds(sec, "gs")));
    const auto got = read_certificate(gs, milliseconds(5000), [&](const msg::SafeRegion& m) {
      return m.epoch() == mission.final_epoch;
    });
    ASSERT_TRUE(got.has_value()) << "the ground station got no certificate";
    EXPECT_EQ(got->epoch(), mission.final_epoch);
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::cout << "secure late joiner: certificate after " << ms << " ms (handshake included)\n";

  transport::Participant outsider(transport::ParticipantOptions::named("outsider"));
  EXPECT_FALSE(read_certificate(outsider, milliseconds(3000)).has_value())
      << "an unauthenticated participant read a certificate";
  transport::Writer<msg::SafeRegion> forged(outsider, topics::safe_region("scout"),
                                            Role::kCertificate);
  transport::Writer<msg::VelocityCommand> cmd(outsider, topics::cmd_vel("scout"), Role::kStream);
  ASSERT_TRUE(forged.write(whole_grid_forgery(s, 1000)));
  EXPECT_FALSE(ever_matched(forged, milliseconds(2000))) << "a secure reader matched an outsider";
  EXPECT_EQ(cmd.matched(), 0);
  // Nothing of it reached the mission's participants: the gs identity still reads the genuine one.
  transport::Participant gs(secure_options("gs-after", creds(sec, "gs")));
  const auto after = read_certificate(gs, milliseconds(5000), [&](const msg::SafeRegion& m) {
    return m.epoch() == mission.final_epoch;
  });
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->epoch(), mission.final_epoch);
  EXPECT_NE(after->header().seq(), 1000u);

  // Control: the same outsider reads an insecure scout (its status) on the same domain, and the
  // secure scout's status never.
  Process plain_scout(bin("saegt-scout"),
                      {"--insecure", "--agent", "plain", "--scenario", kScenario, "--linger", "30"},
                      dir + "/plain_scout.log");
  transport::Reader<msg::MissionStatus> plain(outsider, topics::status("plain"), Role::kStream);
  transport::Reader<msg::MissionStatus> secure(outsider, topics::status("scout"), Role::kStream);
  EXPECT_TRUE(wait_sample(
                  plain, [](const msg::MissionStatus&) { return true; }, milliseconds(5000))
                  .has_value())
      << "control: the outsider reads an insecure scout";
  EXPECT_FALSE(wait_sample(
                   secure, [](const msg::MissionStatus&) { return true; }, milliseconds(1000))
                   .has_value());
}

// An authenticated participant without the scout's grant cannot certify: its own access control
// refuses the writer (exit-2 class error), and when it disables that check (a governance without
// write access control, signed with the mission's permissions CA, as a compromised host could
// make), the mission's readers check its permissions and do not match it. The same trick with
// the scout's identity matches (the control).
TEST(Dds, OnlyTheScoutsIdentityMayCertify) {
  const std::string dir = work_dir("sec_grant");
  const std::string sec = make_credentials(dir);
  LingeringMission mission(dir, sec);
  const scenario::Scenario s = scenario::load_scenario(kScenario);
  for (const std::string identity : {"rover", "gs", "sim"}) {
    transport::Participant p(secure_options("no-grant-" + identity, creds(sec, identity)));
    EXPECT_THROW(
        create_writer<msg::SafeRegion>(p, topics::safe_region("scout"), Role::kCertificate),
        core::ConfigError)
        << identity;
  }
  // A rogue: the rover's genuine identity (it authenticates), and a permissions document that
  // grants it the scout's topics, signed by a permissions CA of its own (what a compromised
  // rover host could make). Locally consistent, so its writer exists; the mission's
  // participants check its permissions against the mission's permissions CA and refuse it.
  const std::string rogue_dir = make_credentials(dir + "/rogue");
  const std::string rogue_perms = dir + "/rogue_permissions.p7s";
  security::Identity as_scout{"rover", security::Role::kScout};
  std::string grant =
      security::permissions_xml(as_scout, security::subject_of(sec + "/rover/cert.pem"),
                                std::chrono::system_clock::now() - std::chrono::hours(1),
                                std::chrono::system_clock::now() + std::chrono::hours(24));
  for (std::size_t at = 0; (at = grant.find("saegt/rover/", at)) != std::string::npos;) {
    grant.replace(at, 12, "saegt/scout/");
  }
  security::sign_document(grant, rogue_dir + "/permissions_ca.pem",
                          rogue_dir + "/private/permissions_ca.key.pem", rogue_perms);
  security::Credentials rogue = creds(sec, "rover");
  rogue.permissions_ca = rogue_dir + "/permissions_ca.pem";
  rogue.permissions = rogue_perms;
  rogue.governance = rogue_dir + "/governance.p7s";
  // A reader of the mission (the ground station's identity) that must never see the forgery.
  transport::Participant gs(secure_options("gs-watch", creds(sec, "gs")));
  transport::Reader<msg::SafeRegion> watch(gs, topics::safe_region("scout"), Role::kCertificate);
  ASSERT_TRUE(wait_sample(
                  watch, [](const msg::SafeRegion&) { return true; }, milliseconds(5000))
                  .has_value());
  auto forge = [&](const std::string& name, const security::Credentials& c, milliseconds ms) {
    transport::Participant p(secure_options(name, c));
    transport::Writer<msg::SafeRegion> w(p, topics::safe_region("scout"), Role::kCertificate);
    EXPECT_TRUE(w.write(whole_grid_forgery(s, 2000)));
    const bool matched = ever_matched(w, ms);
    const bool seen = wait_sample(
                          watch, [](const msg::SafeRegion& m) { return m.header().seq() == 2000; },
                          milliseconds(matched ? 3000 : 500))
                          .has_value();
    return std::make_pair(matched, seen);
  };
  const auto [rogue_matched, rogue_seen] = forge("rogue-rover", rogue, milliseconds(3000));
  EXPECT_FALSE(rogue_matched) << "a mission reader matched the rogue rover's certificate writer";
  EXPECT_FALSE(rogue_seen) << "the mission's reader took the rogue rover's forgery";
  // Control: the same forgery under the scout's genuine credentials reaches the reader (it is
  // what the scout's grant allows: identity, not content, decides who may certify).
  const auto [scout_matched, scout_seen] =
      forge("scout-writer", creds(sec, "scout"), milliseconds(5000));
  EXPECT_TRUE(scout_matched) << "control: the scout's identity should match";
  EXPECT_TRUE(scout_seen) << "control: the reader should take the scout identity's sample";
}

// Bad credentials stop every executable before it starts: one line naming the file and why,
// exit status 2. And what the pre-check stops, Fast DDS refuses too.
TEST(Dds, BadCredentialsAreRefusedWithOneLine) {
  const std::string dir = work_dir("sec_bad");
  const std::string sec = make_credentials(dir);
  auto start_scout = [&](const std::string& credentials) {
    return run_command(bin("saegt-scout"), {"--scenario", kScenario, "--security", credentials},
                       std::chrono::milliseconds(20000));
  };
  auto expect_refused = [&](const std::string& credentials, const std::string& file,
                            const std::string& reason) {
    const CommandResult r = start_scout(credentials);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
  };
  auto copy_of = [&](const std::string& name) {
    const std::string d = dir + "/" + name;
    fs::remove_all(d);
    fs::copy(sec, d, fs::copy_options::recursive);
    return d;
  };
  // No credentials at all.
  {
    const CommandResult r = run_command(bin("saegt-scout"), {"--scenario", kScenario},
                                        std::chrono::milliseconds(20000));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--security"), std::string::npos) << r.err;
  }
  // Expired.
  const std::string expired = copy_of("expired");
  ASSERT_EQ(run_command(bin("saegt"), {"security", "issue", expired, "scout", "--not-before",
                                       "2020-01-01T00:00:00", "--days", "30"})
                .status,
            0);
  expect_refused(expired, expired + "/scout/cert.pem", "expired on 2020-01-31");
  // Not yet valid.
  const std::string future = copy_of("future");
  ASSERT_EQ(run_command(bin("saegt"), {"security", "issue", future, "scout", "--not-before",
                                       "2099-01-01T00:00:00"})
                .status,
            0);
  expect_refused(future, future + "/scout/cert.pem", "not yet valid");
  // Signed by another CA.
  const std::string other = make_credentials(dir + "/other_ca");
  const std::string foreign = copy_of("foreign");
  for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"}) {
    fs::copy_file(other + "/scout/" + f, foreign + "/scout/" + f,
                  fs::copy_options::overwrite_existing);
  }
  expect_refused(foreign, foreign + "/scout/cert.pem", "signed by another CA");
  // A key that is not the certificate's.
  const std::string mismatched = copy_of("mismatched");
  fs::copy_file(sec + "/rover/key.pem", mismatched + "/scout/key.pem",
                fs::copy_options::overwrite_existing);
  expect_refused(mismatched, mismatched + "/scout/key.pem", "not the certificate's");
  // Altered permissions (a grant widened by hand).
  const std::string altered = copy_of("altered");
  {
    std::ifstream in(altered + "/rover/permissions.p7s");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const auto at = text.find("saegt/rover/plan");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 16, "saegt/scout/safe");
    std::ofstream(altered + "/rover/permissions.p7s") << text;
  }
  {
    const CommandResult r =
        run_command(bin("saegt-rover"), {"--scenario", kScenario, "--security", altered},
                    std::chrono::milliseconds(20000));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(altered + "/rover/permissions.p7s"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("does not verify"), std::string::npos) << r.err;
  }
  // Someone else's permissions (signed, but for another subject).
  const std::string swapped = copy_of("swapped");
  fs::copy_file(sec + "/rover/permissions.p7s", swapped + "/scout/permissions.p7s",
                fs::copy_options::overwrite_existing);
  expect_refused(swapped, swapped + "/scout/permissions.p7s", "CN=rover");
  // A missing file, through launch: nothing is started, nothing written.
  const std::string missing = copy_of("missing");
  fs::remove(missing + "/sim/key.pem");
  {
    const CommandResult r = run_command(
        bin("saegt"),
        {"launch", "--scenario", kScenario, "--out", dir + "/launch_out", "--security", missing},
        std::chrono::milliseconds(20000));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(missing + "/sim/key.pem: got no such file"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/launch_out"));
  }
  // Fast DDS itself refuses the expired identity (the pre-check is not the only guard).
  EXPECT_THROW(transport::Participant p(secure_options("expired", creds(expired, "scout"))),
               core::ConfigError);
}

// Participants with credentials of another CA (complete and consistent in themselves) are
// refused at runtime: a stranger of another identity CA reads nothing, and an intruder with the
// ground station's genuine identity but permissions signed by another permissions CA is refused
// by the mission's participants, which report it as a SECURITY_DENIED event and in their logs.
TEST(Dds, ParticipantsOfAnotherCaAreRefusedAtRuntime) {
  const std::string dir = work_dir("sec_other_ca");
  const std::string sec = make_credentials(dir);
  const std::string other = make_credentials(dir + "/other");
  LingeringMission mission(dir, sec);
  transport::Participant gs(secure_options("gs-events", creds(sec, "gs")));
  transport::Reader<msg::MissionEvent> events(gs, topics::events("scout"), Role::kEvent);
  ASSERT_TRUE(wait_sample(
                  events, [](const msg::MissionEvent& e) { return e.code() == msg::EVENT_STARTED; },
                  milliseconds(5000))
                  .has_value());
  const auto denied_event = [&](const std::string& needle) {
    return wait_sample(
        events,
        [&](const msg::MissionEvent& e) {
          return e.code() == msg::EVENT_SECURITY_DENIED &&
                 e.text().find(needle) != std::string::npos;
        },
        milliseconds(5000));
  };
  {
    // A ground station of another identity CA sends the handshake request (its GUID prefix sorts
    // first); the mission's participants refuse it and report it.
    transport::Participant stranger(secure_options("stranger", creds(other, "gs")));
    EXPECT_FALSE(read_certificate(stranger, milliseconds(3000)).has_value())
        << "a participant of another CA read a certificate";
    const auto refused = denied_event(stranger.guid_prefix());
    ASSERT_TRUE(refused.has_value()) << mission.scout.log();
    EXPECT_EQ(refused->data.severity(), msg::SEVERITY_ERROR);
    EXPECT_NE(refused->data.text().find("refused"), std::string::npos) << refused->data.text();
  }
  // A stranger process that starts after the mission (as an intruder would), with the mission's
  // identity but permissions of its own: the mission's participants authenticate it, refuse its
  // permissions, and report it.
  const std::string rogue = dir + "/rogue";
  fs::copy(sec, rogue, fs::copy_options::recursive);
  fs::copy_file(other + "/permissions_ca.pem", rogue + "/permissions_ca.pem",
                fs::copy_options::overwrite_existing);
  fs::copy_file(other + "/governance.p7s", rogue + "/governance.p7s",
                fs::copy_options::overwrite_existing);
  security::Identity gs_id{"gs", security::Role::kScout};
  security::sign_document(
      security::permissions_xml(gs_id, security::subject_of(sec + "/gs/cert.pem"),
                                std::chrono::system_clock::now() - std::chrono::hours(1),
                                std::chrono::system_clock::now() + std::chrono::hours(1)),
      other + "/permissions_ca.pem", other + "/private/permissions_ca.key.pem",
      rogue + "/gs/permissions.p7s");
  Process intruder(
      bin("saegt-gs"),
      {"echo", topics::safe_region("scout"), "--count", "1", "--timeout", "3", "--security", rogue},
      dir + "/intruder.log");
  EXPECT_EQ(intruder.wait(milliseconds(10000)).value_or(-1), 1) << intruder.log();
  EXPECT_NE(intruder.log().find("0 of 1 samples"), std::string::npos) << intruder.log();
  // Its identity is the mission's, its permissions are signed by another permissions CA.
  const auto denied = denied_event("permissions");
  ASSERT_TRUE(denied.has_value()) << mission.scout.log();
  EXPECT_EQ(denied->data.severity(), msg::SEVERITY_ERROR);
  // Logged as every event is: "<time> saegt-scout error: event security_denied #n (...): ...".
  EXPECT_NE(mission.scout.log().find("error: event security_denied"), std::string::npos)
      << mission.scout.log();
  EXPECT_NE(mission.scout.log().find("refused by DDS Security"), std::string::npos)
      << mission.scout.log();
}

// Fast DDS derives a secure participant's GUID prefix from its certificate subject, and the lower
// one sends the handshake request: the late-joining ground station must be the lowest, or its
// handshake with a running mission waits for Fast DDS's 1 s resend (see docs/security.md).
TEST(Dds, SecureIdentitiesSortGroundStationFirst) {
  const std::string dir = work_dir("sec_rank");
  const std::string sec = make_credentials(dir);
  std::vector<std::string> prefixes;
  for (const std::string id : {"gs", "rover", "scout", "sim"}) {
    transport::Participant p(secure_options("rank-" + id, creds(sec, id)));
    const std::string expected = security::guid_prefix_of(creds(sec, id).certificate);
    EXPECT_EQ(p.guid_prefix().substr(0, expected.size()), expected) << id;
    prefixes.push_back(p.guid_prefix());
  }
  EXPECT_TRUE(std::is_sorted(prefixes.begin(), prefixes.end()))
      << prefixes[0] << " " << prefixes[1] << " " << prefixes[2] << " " << prefixes[3];
}

// Ground stations that read one certificate and leave at once, over and over, from a secure
// certificate writer (this process, with the scout's identity): the writer keeps serving. Fast
// DDS 2.9.1 aborted such a writer (an assert in SecurityManager::encode_rtps_message) in about
// one of 100 joins until the transport let endpoints settle; see transport.cpp.
TEST(Dds, SecureWriterOutlivesGroundStationsThatLeaveAtOnce) {
  const std::string dir = work_dir("sec_churn");
  const std::string sec = make_credentials(dir);
  const scenario::Scenario s = scenario::load_scenario(kScenario);
  transport::Participant scout(secure_options("churn-scout", creds(sec, "scout")));
  transport::Writer<msg::SafeRegion> out(scout, topics::safe_region("scout"), Role::kCertificate);
  ASSERT_TRUE(out.write(fake_certificate(s, 1)));
  // Without the settling this process aborted 3.7 s into the loop (about ten joins); with it,
  // 200 joins passed.
  for (int i = 0; i < 40; ++i) {
    Process echo(
        bin("saegt-gs"),
        {"echo", topics::safe_region("scout"), "--count", "1", "--timeout", "5", "--security", sec},
        dir + "/echo.log");
    ASSERT_EQ(echo.wait(milliseconds(10000)).value_or(-1), 0) << i << ": " << echo.log();
  }
}

// The ground station's identity echoes, records and renders a secure mission, and may write
// nothing at all.
TEST(Dds, GroundStationIdentityReadsButCannotWrite) {
  const std::string dir = work_dir("sec_gs");
  const std::string sec = make_credentials(dir);
  LingeringMission mission(dir, sec);
  // The final certificate is the last keyframe or a delta against it: echo both topics (the
  // delta topic keeps the last 8, oldest first).
  std::uint64_t newest_seq = 0, newest_epoch = 0;
  for (const std::string& topic :
       {topics::safe_region("scout"), topics::safe_region_delta("scout")}) {
    const bool deltas = topic == topics::safe_region_delta("scout");
    Process echo(bin("saegt-gs"),
                 {"echo", topic, "--count", deltas ? "8" : "1", "--json", "--timeout", "3",
                  "--security", sec},
                 dir + "/echo.log");
    const int code = echo.wait(milliseconds(10000)).value_or(-1);
    if (!deltas) {
      ASSERT_EQ(code, 0) << echo.log();
    }
    std::istringstream lines(echo.log());
    for (std::string l; std::getline(lines, l);) {
      const auto j = nlohmann::json::parse(l, nullptr, false);
      if (!j.is_object() || !j.contains("header")) continue;
      if (j["header"]["seq"].get<std::uint64_t>() > newest_seq) {
        newest_seq = j["header"]["seq"].get<std::uint64_t>();
        newest_epoch = j["epoch"].get<std::uint64_t>();
      }
    }
  }
  EXPECT_EQ(newest_epoch, mission.final_epoch);
  Process rec(bin("saegt-gs"),
              {"record", "--out", dir + "/rec.jsonl", "--duration", "2", "--security", sec},
              dir + "/rec.log");
  ASSERT_EQ(rec.wait(milliseconds(10000)).value_or(-1), 0) << rec.log();
  std::ifstream f(dir + "/rec.jsonl");
  std::string l;
  std::set<std::string> seen;
  std::getline(f, l);
  while (std::getline(f, l)) seen.insert(nlohmann::json::parse(l)["topic"]);
  EXPECT_TRUE(seen.count(topics::safe_region("scout"))) << rec.log();
  Process render(bin("saegt-gs"),
                 {"render", "--out", dir + "/gs", "--timeout", "5", "--security", sec},
                 dir + "/render.log");
  ASSERT_EQ(render.wait(milliseconds(10000)).value_or(-1), 0) << render.log();
  EXPECT_GT(fs::file_size(dir + "/gs/certificate.png"), 1000u);

  transport::Participant p(secure_options("gs-writer", creds(sec, "gs")));
  EXPECT_THROW(create_writer<msg::SafeRegion>(p, topics::safe_region("scout"), Role::kCertificate),
               core::ConfigError);
  EXPECT_THROW(create_writer<msg::VelocityCommand>(p, topics::cmd_vel("rover"), Role::kStream),
               core::ConfigError);
  EXPECT_THROW(create_writer<msg::AgentState>(p, topics::state("scout"), Role::kStream),
               core::ConfigError);
  EXPECT_THROW(create_writer<msg::MissionGoal>(p, topics::kGoal, Role::kCertificate),
               core::ConfigError);
  EXPECT_THROW(create_writer<msg::MissionEvent>(p, topics::events("gs"), Role::kEvent),
               core::ConfigError);
  // The refusal names the topic and the permissions file.
  try {
    transport::Writer<msg::SafeRegion> w(p, topics::safe_region("scout"), Role::kCertificate);
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(sec + "/gs/permissions.p7s"), std::string::npos)
        << e.what();
  }
}

// rover_escort secure (per-run credentials) and insecure: the same metrics and trace.
TEST(Dds, SecureMissionEqualsInsecureMission) {
  const std::string dir = work_dir("sec_same");
  const std::string scenario = source("config/scenarios/rover_escort.yaml");
  auto run = [&](const std::string& name, bool insecure) {
    std::vector<std::string> args = {"launch",         "--scenario", scenario, "--out",
                                     dir + "/" + name, "--timeout",  "300"};
    if (insecure) args.push_back("--insecure");
    Process launch(bin("saegt"), args, dir + "/" + name + ".log");
    EXPECT_EQ(launch.wait(milliseconds(320000)).value_or(-1), 0) << launch.log();
    return launch.log();
  };
  const std::string secure_log = run("secure", false);
  EXPECT_NE(secure_log.find("DDS Security, credentials in " + dir + "/secure/security"),
            std::string::npos)
      << secure_log;
  EXPECT_NE(secure_log.find("attach a ground station: "), std::string::npos);
  run("insecure", true);
  auto metrics = [&](const std::string& name) {
    nlohmann::json m = read_json(dir + "/" + name + "/metrics.json");
    for (const char* k : {"wall_time_s", "iteration_compute_ms", "lockstep_wall_s",
                          "startup_wall_s", "lockstep_profile"}) {
      m.erase(k);
    }
    return m;
  };
  EXPECT_EQ(metrics("secure"), metrics("insecure"));
  auto text = [](const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  const std::string trace = text(dir + "/secure/trace.csv");
  EXPECT_GT(trace.size(), 1000u);
  EXPECT_EQ(trace, text(dir + "/insecure/trace.csv"));
  EXPECT_TRUE(read_json(dir + "/secure/metrics.json")["rover_reached_goal"].get<bool>());
}

}  // namespace
}  // namespace saegt::test

namespace saegt::test {
namespace {

// A network namespace of this test (removed on destruction): its own loopback, nothing else.
struct Netns {
  Netns() : name("saegt-cap-" + std::to_string(::getpid())) {
    run_command("/usr/sbin/ip", {"netns", "del", name});
    ok = run_command("/usr/sbin/ip", {"netns", "add", name}).status == 0 &&
         run_command("/usr/sbin/ip", {"-n", name, "link", "set", "lo", "up"}).status == 0;
  }
  ~Netns() { run_command("/usr/sbin/ip", {"netns", "del", name}); }
  std::string name;
  bool ok = false;
};

// The default mission over UDP only (shared memory off, so every byte crosses the namespace's
// loopback), secure and insecure, captured with tcpdump inside a network namespace this test
// creates: the secure capture holds neither the mission id nor the certificate's payload bytes;
// the insecure one (the control) holds both.
TEST(Dds, SecureUdpTrafficCarriesNoPlaintext) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (ip netns)";
  const std::string tcpdump = "/usr/bin/tcpdump";
  ASSERT_TRUE(fs::exists(tcpdump)) << "tcpdump missing: deploy/install-deps.sh installs it";
  Netns ns;
  ASSERT_TRUE(ns.ok) << "cannot create network namespace " << ns.name;
  const std::string dir = work_dir("sec_capture");
  // The loopback profile without its shared-memory transport.
  std::string profile = file_bytes(source("deploy/dds/loopback.xml"));
  const std::string shm = "<transport_id>saegt_shm</transport_id>\n          <transport_id>";
  const auto at = profile.find(shm);
  ASSERT_NE(at, std::string::npos);
  profile.replace(at, shm.size(), "<transport_id>");
  ASSERT_EQ(profile.find("<transport_id>saegt_shm</transport_id>\n        </userTransports>"),
            std::string::npos);
  std::ofstream(dir + "/udp_only.xml") << profile;

  auto capture = [&](const std::string& name, bool insecure) {
    const std::string pcap = dir + "/" + name + ".pcap";
    Process dump("/usr/sbin/ip",
                 {"netns", "exec", ns.name, tcpdump, "-i", "lo", "-U", "-Z", "root", "-w", pcap},
                 dir + "/" + name + "_tcpdump.log");
    EXPECT_TRUE(eventually([&] { return dump.log().find("listening on lo") != std::string::npos; },
                           milliseconds(10000)))
        << dump.log();
    std::vector<std::string> args = {"netns",
                                     "exec",
                                     ns.name,
                                     bin("saegt"),
                                     "launch",
                                     "--scenario",
                                     kScenario,
                                     "--out",
                                     dir + "/" + name,
                                     "--profile",
                                     dir + "/udp_only.xml",
                                     "--quiet"};
    if (insecure) args.push_back("--insecure");
    const CommandResult r = run_command("/usr/sbin/ip", args, std::chrono::minutes(3));
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    dump.stop();  // SIGTERM: tcpdump flushes and exits
    return file_bytes(pcap);
  };
  const scenario::Scenario s = scenario::load_scenario(kScenario);
  const std::string mission_id = scenario::mission_id(s);
  // The certificate's Lipschitz constant as CDR puts it on the wire (IEEE-754, little-endian).
  const double lipschitz = s.scout.explorer.safety.lipschitz;
  std::string payload(8, '\0');
  std::memcpy(payload.data(), &lipschitz, 8);

  const std::string plain = capture("insecure", true);
  ASSERT_GT(plain.size(), 100000u);
  EXPECT_NE(plain.find(mission_id), std::string::npos) << "control: plaintext mission id";
  EXPECT_NE(plain.find(payload), std::string::npos) << "control: plaintext certificate payload";

  const std::string secure = capture("secure", false);
  ASSERT_GT(secure.size(), 100000u) << "the secure mission sent nothing over UDP";
  EXPECT_EQ(secure.find(mission_id), std::string::npos) << "mission id in plaintext";
  EXPECT_EQ(secure.find(payload), std::string::npos) << "certificate payload in plaintext";
  std::cout << "captured " << plain.size() << " bytes insecure, " << secure.size()
            << " bytes secure\n";
}

}  // namespace
}  // namespace saegt::test
