// The only translation unit that includes Fast DDS headers (about 5 s to compile).
#include "transport.hpp"

#include <fastrtps/rtps/common/SerializedPayload.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <tinyxml2.h>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "paths.hpp"
#include "saegt/core/error.hpp"
#include "saegt_msgsPubSubTypes.h"
#include "shared_memory.hpp"

namespace saegt::transport {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// ---------------------------------------------------------------------------------------------
// Environment and clocks.

int domain_from_env() {
  const char* v = std::getenv("SAEGT_DDS_DOMAIN");
  if (v == nullptr || *v == '\0') return 0;
  char* end = nullptr;
  errno = 0;
  const long d = std::strtol(v, &end, 10);
  SAEGT_THROW_UNLESS(errno == 0 && end != v && *end == '\0' && d >= 0 && d <= 232,
                     "SAEGT_DDS_DOMAIN", std::string("'") + v + "'", "an integer in [0, 232]");
  return static_cast<int>(d);
}

std::string default_profile_file() {
  if (const char* v = std::getenv("SAEGT_DDS_PROFILE"); v != nullptr && *v != '\0') return v;
  return paths::data_file("dds/loopback.xml");
}

namespace {
std::uint64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec);
}
}  // namespace

std::uint64_t monotonic_ns() {
  return clock_ns(CLOCK_MONOTONIC);
}
std::uint64_t wall_ns() {
  return clock_ns(CLOCK_REALTIME);
}

// ---------------------------------------------------------------------------------------------
// Type supports.

template <typename T>
struct PubSubOf;
#define SAEGT_PUBSUB(Name)              \
  template <>                           \
  struct PubSubOf<msg::Name> {          \
    using type = msg::Name##PubSubType; \
  };
SAEGT_FOR_EACH_MSG(SAEGT_PUBSUB)
#undef SAEGT_PUBSUB

// The registered type of a participant, with getKey() serialised. fastddsgen 2.3's getKey()
// serialises the key into a buffer and an MD5 object that are members of the type object, and
// Fast DDS shares that object between every writer and reader of the type in the participant:
// a write on one thread and a sample received on a reception thread raced on them
// (ThreadSanitizer, the simulator writing its status while it received an agent's), which can
// give a sample the key hash of another, i.e. put it in the wrong instance. The lock costs
// O(1) per write or received sample of a keyed type.
template <typename Generated>
class KeyLockedType final : public Generated {
 public:
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override {
    std::lock_guard<std::mutex> lock(key_mutex_);
    return Generated::getKey(data, handle, force_md5);
  }

 private:
  std::mutex key_mutex_;
};

// ---------------------------------------------------------------------------------------------
// Participant.

namespace {

// Refusals Fast DDS only logs (a remote participant's permissions that fail verification, a
// remote endpoint its permissions do not grant): its security errors, taken from its log thread
// into a process-wide queue, next to the refusals its listener reports.
std::mutex g_refusal_mutex;
std::vector<std::string> g_logged_refusals;

// Fast DDS's log, taken over once per process: by default it prints to stdout, where the tools
// write their output. Security errors go to the refusal queue (and stderr); the parser's errors
// while a profile file loads are kept for its one-line refusal, not printed; every other entry
// goes to stderr, one line each.
std::mutex g_parse_mutex;
std::condition_variable g_parse_cv;
bool g_parsing = false;
bool g_parse_failed = false;  // Fast DDS's last word on a file it refused was consumed
std::vector<std::string> g_parse_errors;

class ProcessLogConsumer : public eprosima::fastdds::dds::LogConsumer {
 public:
  void Consume(const eprosima::fastdds::dds::Log::Entry& entry) override {
    using Log = eprosima::fastdds::dds::Log;
    const std::string category = entry.context.category ? entry.context.category : "";
    const bool loading = entry.message.rfind("Problem loading XML file", 0) == 0;
    if (category.rfind("XML", 0) == 0 || loading) {
      std::lock_guard<std::mutex> lock(g_parse_mutex);
      if (g_parsing) {
        if (g_parse_errors.size() < 64 && !loading) g_parse_errors.push_back(entry.message);
        if (loading) {
          g_parse_failed = true;
          g_parse_cv.notify_all();
        }
        return;
      }
    }
    const bool error = entry.kind == Log::Kind::Error;
    const bool security =
        category.rfind("SECURITY", 0) == 0 ||
        entry.message.find("Security manager returns an error") != std::string::npos;
    if (error && security) {
      std::lock_guard<std::mutex> lock(g_refusal_mutex);
      if (g_logged_refusals.size() < 1024) {
        g_logged_refusals.push_back("refused by DDS Security (" + category + "): " + entry.message);
      }
    }
    std::string line = "Fast DDS " + category + (error ? " error: " : " warning: ") + entry.message;
    std::replace(line.begin(), line.end(), '\n', ' ');
    std::fprintf(stderr, "%s\n", line.c_str());
  }
};

void take_over_log() {
  static std::once_flag once;
  std::call_once(once, [] {
    eprosima::fastdds::dds::Log::ClearConsumers();
    eprosima::fastdds::dds::Log::RegisterConsumer(std::make_unique<ProcessLogConsumer>());
  });
}

void watch_security_log() {
  take_over_log();
}

// How long a secure participant keeps its endpoints after the last discovery activity before it
// deletes any (see Participant::Impl::settle).
constexpr std::chrono::milliseconds kSecureSettle{300};

// Records discoveries only (it runs on a middleware thread), and when the last one happened.
class DiscoveryListener : public fdds::DomainParticipantListener {
 public:
  // Only arrivals count as activity (a newly matched endpoint is what is served through the
  // flow-controller thread); counting removals would chain the settling of processes that leave
  // together.
  void on_participant_discovery(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    if (info.status == Status::DISCOVERED_PARTICIPANT) touch();
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    if (info.status == Status::DISCOVERED_READER) touch();
  }
  void onParticipantAuthentication(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
    if (info.status == Status::AUTHORIZED_PARTICIPANT) touch();
    if (info.status != Status::UNAUTHORIZED_PARTICIPANT) return;
    std::ostringstream guid;
    guid << info.guid.guidPrefix;
    std::lock_guard<std::mutex> lock(mutex_);
    if (refusals_.size() < 1024) {
      refusals_.push_back("participant " + guid.str() +
                          " refused: authentication or join access control failed");
    }
  }
  std::vector<std::string> take_refusals() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out;
    out.swap(refusals_);
    return out;
  }
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status != Status::DISCOVERED_WRITER) return;
    touch();
    std::lock_guard<std::mutex> lock(mutex_);
    topics_.insert({info.info.topicName().to_string(), info.info.typeName().to_string()});
  }
  std::vector<TopicInfo> topics() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {topics_.begin(), topics_.end()};
  }
  void add(const TopicInfo& t) {
    std::lock_guard<std::mutex> lock(mutex_);
    topics_.insert(t);
  }
  // Marks discovery activity now (also called when a local endpoint is created).
  void touch() { last_activity_ns_.store(monotonic_ns()); }
  std::uint64_t last_activity_ns() const { return last_activity_ns_.load(); }

 private:
  std::atomic<std::uint64_t> last_activity_ns_{0};
  mutable std::mutex mutex_;
  std::set<TopicInfo> topics_;
  std::vector<std::string> refusals_;
};

const char* role_name(Role role) {
  switch (role) {
    case Role::kCertificate:
      return "certificate";
    case Role::kStream:
      return "stream";
    case Role::kEvent:
      return "event";
    case Role::kRecord:
      return "record";
  }
  return "stream";
}

}  // namespace

struct Participant::Impl {
  DiscoveryListener listener;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::map<std::string, fdds::Topic*> topics;
  std::set<std::string> registered;
  std::mutex mutex;
  int domain = 0;
  std::optional<security::Credentials> security;

  // Writer liveliness. Fast DDS 2.9.1 tracks a remote writer's AUTOMATIC liveliness in one
  // manager per participant, and any WLP message or sample from *any* remote participant asserts
  // every AUTOMATIC writer it tracks (WLPListener::onNewCacheChangeAdded,
  // LivelinessManager::assert_liveliness): while some other participant lives, the writer of a
  // SIGKILLed or frozen process never expires, and only the participant lease removes it. The
  // profiles therefore give liveliness-watched writers MANUAL_BY_TOPIC, which is asserted per
  // writer, and this thread asserts them (a heartbeat each) every tenth of their shortest lease:
  // a writer is alive while its process runs, and a lease expires by loss alone only when ten
  // heartbeats in a row are lost (at 20 % loss, 1e-7 per period). A sample asserts its writer's
  // liveliness at every reader that receives it (StatefulReader::processDataMsg), so a writer
  // that wrote within the last period is not asserted again: the lockstep writers, which write
  // every tick, send no liveliness heartbeats at all (in a 12-agent fleet they were a tenth of
  // every RTPS message, each encrypted under DDS Security). The largest gap between two
  // assertions is two periods, once, when a writer falls silent. Cost: O(writers) per period.
  struct ManualWriter {
    fdds::DataWriter* writer;
    const std::atomic<std::int64_t>* last_write_ns;  ///< steady clock; the Writer's own
  };
  std::mutex live_mutex;
  std::condition_variable live_cv;
  std::vector<ManualWriter> manual_writers;
  std::chrono::nanoseconds live_period = std::chrono::hours(1);
  bool live_stop = false;
  std::thread live_thread;

  void watch_liveliness(fdds::DataWriter* w, const fdds::DataWriterQos& qos,
                        const std::atomic<std::int64_t>* last_write_ns) {
    if (qos.liveliness().kind != fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS ||
        qos.liveliness().lease_duration == eprosima::fastrtps::c_TimeInfinite) {
      return;
    }
    const auto& lease = qos.liveliness().lease_duration;
    const std::chrono::nanoseconds period(
        (static_cast<std::int64_t>(lease.seconds) * 1000000000 + lease.nanosec) / 10);
    std::lock_guard<std::mutex> lock(live_mutex);
    manual_writers.push_back({w, last_write_ns});
    live_period = std::min(live_period, std::max(period, std::chrono::nanoseconds(1000000)));
    if (!live_thread.joinable()) {
      live_thread = std::thread([this] {
        std::unique_lock<std::mutex> lk(live_mutex);
        while (!live_stop) {
          const auto now = static_cast<std::int64_t>(monotonic_ns());
          for (const ManualWriter& x : manual_writers) {
            if (now - x.last_write_ns->load(std::memory_order_relaxed) >= live_period.count()) {
              x.writer->assert_liveliness();
            }
          }
          live_cv.wait_for(lk, live_period, [this] { return live_stop; });
        }
      });
    }
  }
  void unwatch_liveliness(fdds::DataWriter* w) {
    std::lock_guard<std::mutex> lock(live_mutex);
    manual_writers.erase(std::remove_if(manual_writers.begin(), manual_writers.end(),
                                        [w](const ManualWriter& x) { return x.writer == w; }),
                         manual_writers.end());
  }
  void stop_liveliness() {
    {
      std::lock_guard<std::mutex> lock(live_mutex);
      live_stop = true;
    }
    live_cv.notify_all();
    if (live_thread.joinable()) live_thread.join();
  }

  // Works around a race in Fast DDS 2.9.1 that aborts a *remote* secure process: a reliable
  // writer hands the history it owes a newly matched reader (a late joiner's first certificate,
  // the discovery data) to its flow-controller thread, which flushes it outside the writer's
  // lock; if the reader is removed in that window, the RTPS-protected send finds no receiver and
  // trips `assert(receiving_list.size() > 0)` in SecurityManager::encode_rtps_message (Debian
  // builds keep asserts). A secure participant therefore deletes no endpoint, and does not leave,
  // until kSecureSettle after its last discovery activity or endpoint creation: a ground-station
  // `echo --count 1` exits up to 0.3 s later, and the mission it watched keeps running.
  void settle() const {
    if (!security) return;
    const std::uint64_t until =
        listener.last_activity_ns() +
        static_cast<std::uint64_t>(std::chrono::nanoseconds(kSecureSettle).count());
    const std::uint64_t now = monotonic_ns();
    if (now < until) std::this_thread::sleep_for(std::chrono::nanoseconds(until - now));
  }

  // A writer or reader a secure participant may not create is a credentials problem (exit 2);
  // Fast DDS only logs it.
  [[noreturn]] void refused(const std::string& what, const std::string& topic) const {
    if (security) {
      throw core::ConfigError(topic, "a " + what + " for identity '" + security->identity + "'",
                              "a topic its permissions " + security->permissions + " grant");
    }
    throw std::runtime_error("DDS: cannot create " + what + " on " + topic);
  }

  template <typename T>
  fdds::Topic* topic(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex);
    fdds::TypeSupport type(new KeyLockedType<typename PubSubOf<T>::type>());
    const std::string type_name = type.get_type_name();
    if (registered.insert(type_name).second) {
      if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
        throw std::runtime_error("DDS: cannot register type " + type_name);
      }
    }
    auto it = topics.find(name);
    if (it != topics.end()) {
      if (it->second->get_type_name() != type_name) {
        throw std::runtime_error("DDS: topic " + name + " already has type " +
                                 it->second->get_type_name() + ", not " + type_name);
      }
      return it->second;
    }
    fdds::Topic* t = participant->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("DDS: cannot create topic " + name);
    topics.emplace(name, t);
    return t;
  }
};

namespace {

// What Fast DDS's parser said, in one line: its first error (the innermost: the element at fault)
// and the profile tag that error was in.
std::string parser_said(const std::vector<std::string>& errors) {
  if (errors.empty()) return "refused by Fast DDS's parser, which gave no reason";
  std::string out = "Fast DDS's parser: " + errors.front();
  for (const std::string& e : errors) {
    if (e.rfind("Error parsing profile's tag", 0) == 0) return out + " (" + e + ")";
  }
  return out;
}

}  // namespace

void load_profile_file(const std::string& file, const std::string& participant_profile,
                       const std::string& key) {
  take_over_log();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // load_profiles() first (Fast DDS otherwise never reads the XML for the default QoS), then our
  // file, which must parse.
  factory->load_profiles();
  // Checked first with tinyxml2 (the parser Fast DDS itself uses), so that a missing or
  // malformed file is one line naming it and the line at fault.
  {
    tinyxml2::XMLDocument doc;
    const tinyxml2::XMLError e = doc.LoadFile(file.c_str());
    if (e == tinyxml2::XML_ERROR_FILE_NOT_FOUND ||
        e == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED ||
        e == tinyxml2::XML_ERROR_FILE_READ_ERROR) {
      throw core::ConfigError(key, "'" + file + "' (" + doc.ErrorName() + ")",
                              "a readable Fast DDS XML profile file");
    }
    if (e != tinyxml2::XML_SUCCESS) {
      throw core::ConfigError(key,
                              "'" + file + "', malformed at line " +
                                  std::to_string(doc.ErrorLineNum()) + " (" + doc.ErrorName() + ")",
                              "a well-formed Fast DDS XML profile file");
    }
    if (doc.FirstChildElement("dds") == nullptr && doc.FirstChildElement("profiles") == nullptr) {
      throw core::ConfigError(key, "'" + file + "' without <dds> or <profiles>",
                              "a Fast DDS XML profile file");
    }
  }
  {
    std::lock_guard<std::mutex> lock(g_parse_mutex);
    g_parse_errors.clear();
    g_parsing = true;
    g_parse_failed = false;
  }
  const ReturnCode_t rc = factory->load_XML_profiles_file(file);
  // The parser's errors are consumed on Fast DDS's log thread; a refused file's last one is
  // "Problem loading XML file": wait for it (Log::Flush can return while the thread is still
  // consuming), so that nothing of it is printed.
  eprosima::fastdds::dds::Log::Flush();
  std::vector<std::string> errors;
  {
    std::unique_lock<std::mutex> lock(g_parse_mutex);
    if (rc != ReturnCode_t::RETCODE_OK) {
      g_parse_cv.wait_for(lock, std::chrono::seconds(2), [] { return g_parse_failed; });
    }
    g_parsing = false;
    errors.swap(g_parse_errors);
  }
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw core::ConfigError(key, "'" + file + "', " + parser_said(errors),
                            "a Fast DDS 2.9 XML profile file");
  }
  const auto missing = [&](const std::string& what) {
    return core::ConfigError(key, "'" + file + "' without " + what,
                             "a profile file with the participant profile '" + participant_profile +
                                 "', <role>_writer and <role>_reader profiles for the roles "
                                 "certificate, stream and event, and record_reader");
  };
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(participant_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw missing("the participant profile '" + participant_profile + "'");
  }
  // What Fast DDS's parser lets through but refuses (or misbehaves on) later, when a participant
  // or an endpoint is created mid-mission.
  const auto& discovery = qos.wire_protocol().builtin.discovery_config;
  if (!(discovery.leaseDuration_announcementperiod < discovery.leaseDuration)) {
    throw core::ConfigError(
        key,
        "'" + file + "' with participant leaseDuration " +
            std::to_string(static_cast<double>(discovery.leaseDuration.to_ns()) * 1e-9) +
            " s and leaseAnnouncement " +
            std::to_string(static_cast<double>(discovery.leaseDuration_announcementperiod.to_ns()) *
                           1e-9) +
            " s",
        "a participant leaseDuration longer than its leaseAnnouncement");
  }
  const auto check_history = [&](const std::string& profile,
                                 const eprosima::fastrtps::HistoryQosPolicy& h) {
    if (h.kind == eprosima::fastrtps::KEEP_LAST_HISTORY_QOS && h.depth < 1) {
      throw core::ConfigError(key,
                              "'" + file + "' with historyQos depth " + std::to_string(h.depth) +
                                  " in profile '" + profile + "'",
                              "a KEEP_LAST depth of at least 1");
    }
  };
  namespace xml = eprosima::fastrtps::xmlparser;
  for (const Role role : {Role::kCertificate, Role::kStream, Role::kEvent, Role::kRecord}) {
    const std::string name = role_name(role);
    eprosima::fastrtps::PublisherAttributes w;
    if (role != Role::kRecord &&  // (readers only)
        xml::XMLProfileManager::fillPublisherAttributes(name + "_writer", w, false) !=
            xml::XMLP_ret::XML_OK) {
      throw missing("a data_writer profile '" + name + "_writer'");
    }
    if (role != Role::kRecord) check_history(name + "_writer", w.topic.historyQos);
    eprosima::fastrtps::SubscriberAttributes r;
    if (xml::XMLProfileManager::fillSubscriberAttributes(name + "_reader", r, false) !=
        xml::XMLP_ret::XML_OK) {
      throw missing("a data_reader profile '" + name + "_reader'");
    }
    check_history(name + "_reader", r.topic.historyQos);
  }
}

void forget_profiles() {
  eprosima::fastrtps::xmlparser::XMLProfileManager::DeleteInstance();
}

Participant::Participant(const ParticipantOptions& options) : impl_(std::make_unique<Impl>()) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const std::string file =
      options.profile_file.empty() ? default_profile_file() : options.profile_file;
  load_profile_file(file, options.profile);
  {  // what killed participants left in /dev/shm (once per process)
    static std::once_flag reclaim;
    std::call_once(reclaim, [] { reclaim_shared_memory(); });
  }
  impl_->domain = options.domain >= 0 ? options.domain : domain_from_env();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS profile " + options.profile + " vanished from " + file);
  }
  qos.name(options.name);
  impl_->security = options.security;
  if (options.security) {
    watch_security_log();
    const auto& c = *options.security;
    auto& props = qos.properties().properties();
    auto uri = [](const std::string& path) { return "file://" + path; };
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(c.identity_ca));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(c.certificate));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(c.private_key));
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                       uri(c.permissions_ca));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(c.governance));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(c.permissions));
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  impl_->participant = factory->create_participant(static_cast<fdds::DomainId_t>(impl_->domain),
                                                   qos, &impl_->listener, fdds::StatusMask::none());
  if (impl_->participant == nullptr) {
    if (options.security) {
      throw core::ConfigError(
          options.security->certificate,
          "credentials Fast DDS refused for identity '" + options.security->identity + "'",
          "valid credentials of this mission (saegt security check)");
    }
    throw std::runtime_error("DDS: cannot create a participant on domain " +
                             std::to_string(impl_->domain));
  }
  impl_->publisher = impl_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr) {
    throw std::runtime_error("DDS: cannot create a publisher or subscriber");
  }
}

Participant::~Participant() {
  impl_->stop_liveliness();
  if (impl_->participant != nullptr) {
    impl_->settle();
    impl_->participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
  }
}

int Participant::domain() const {
  return impl_->domain;
}

bool Participant::secure() const {
  return impl_->security.has_value();
}

std::string Participant::guid_prefix() const {
  std::ostringstream out;
  out << impl_->participant->guid().guidPrefix;
  return out.str();
}

std::vector<std::string> Participant::take_security_refusals() {
  std::vector<std::string> out = impl_->listener.take_refusals();
  if (impl_->security) {
    std::lock_guard<std::mutex> lock(g_refusal_mutex);
    out.insert(out.end(), g_logged_refusals.begin(), g_logged_refusals.end());
    g_logged_refusals.clear();
  }
  return out;
}

std::vector<TopicInfo> Participant::discovered_topics() const {
  return impl_->listener.topics();
}

// ---------------------------------------------------------------------------------------------
// Writer.

template <typename T>
struct Writer<T>::Impl {
  Participant::Impl* p = nullptr;
  fdds::DataWriter* writer = nullptr;
  std::atomic<std::int64_t> last_write_ns{std::numeric_limits<std::int64_t>::min() / 2};
};

template <typename T>
Writer<T>::Writer(Participant& participant, const std::string& topic, Role role)
    : impl_(std::make_unique<Impl>()) {
  impl_->p = &participant.impl();
  fdds::Topic* t = impl_->p->template topic<T>(topic);
  const std::string profile = std::string(role_name(role)) + "_writer";
  fdds::DataWriterQos qos;
  if (impl_->p->publisher->get_datawriter_qos_from_profile(profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS profile: no data_writer profile '" + profile + "'");
  }
  if (impl_->p->security) qos.data_sharing().off();  // incompatible with the security plugins
  impl_->writer = impl_->p->publisher->create_datawriter(t, qos);
  if (impl_->writer == nullptr) impl_->p->refused("writer", topic);
  impl_->p->watch_liveliness(impl_->writer, qos, &impl_->last_write_ns);
  impl_->p->listener.add({topic, t->get_type_name()});
  impl_->p->listener.touch();
}

template <typename T>
Writer<T>::~Writer() {
  if (impl_ && impl_->writer != nullptr) {
    impl_->p->unwatch_liveliness(impl_->writer);
    impl_->p->settle();
    impl_->p->publisher->delete_datawriter(impl_->writer);
  }
}

template <typename T>
bool Writer<T>::write(const T& sample) {
  const bool ok = impl_->writer->write(const_cast<T*>(&sample));
  if (ok)
    impl_->last_write_ns.store(static_cast<std::int64_t>(monotonic_ns()),
                               std::memory_order_relaxed);
  return ok;
}

template <typename T>
bool Writer<T>::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  const auto ms = timeout.count();
  eprosima::fastrtps::Duration_t d(static_cast<std::int32_t>(ms / 1000),
                                   static_cast<std::uint32_t>((ms % 1000) * 1000000));
  return impl_->writer->wait_for_acknowledgments(d) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

template <typename T>
int Writer<T>::matched() const {
  fdds::PublicationMatchedStatus s;
  impl_->writer->get_publication_matched_status(s);
  return s.current_count;
}

// ---------------------------------------------------------------------------------------------
// Reader.

template <typename T>
struct Reader<T>::Impl {
  Participant::Impl* p = nullptr;
  fdds::DataReader* reader = nullptr;
  WriterStatus status;
  // Reading a status resets its trigger on the StatusCondition; without this a wait set with
  // a pending matched or liveliness change would return at once, forever.
  void refresh() {
    fdds::SubscriptionMatchedStatus m;
    reader->get_subscription_matched_status(m);
    fdds::LivelinessChangedStatus l;
    reader->get_liveliness_changed_status(l);
    status.matched = m.current_count;
    status.alive = l.alive_count;
    status.not_alive_total += l.not_alive_count_change > 0 ? l.not_alive_count_change : 0;
  }
};

template <typename T>
Reader<T>::Reader(Participant& participant, const std::string& topic, Role role)
    : impl_(std::make_unique<Impl>()) {
  impl_->p = &participant.impl();
  fdds::Topic* t = impl_->p->template topic<T>(topic);
  const std::string profile = std::string(role_name(role)) + "_reader";
  fdds::DataReaderQos qos;
  if (impl_->p->subscriber->get_datareader_qos_from_profile(profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS profile: no data_reader profile '" + profile + "'");
  }
  if (impl_->p->security) qos.data_sharing().off();  // incompatible with the security plugins
  impl_->reader = impl_->p->subscriber->create_datareader(t, qos);
  if (impl_->reader == nullptr) impl_->p->refused("reader", topic);
  impl_->p->listener.touch();
  impl_->reader->get_statuscondition().set_enabled_statuses(
      fdds::StatusMask::data_available()
      << fdds::StatusMask::liveliness_changed() << fdds::StatusMask::subscription_matched());
}

template <typename T>
Reader<T>::~Reader() {
  if (impl_ && impl_->reader != nullptr) {
    impl_->p->settle();
    impl_->p->subscriber->delete_datareader(impl_->reader);
  }
}

template <typename T>
std::size_t Reader<T>::take(std::vector<Sample<T>>& out) {
  impl_->refresh();
  std::size_t n = 0;
  Sample<T> s;
  fdds::SampleInfo info;
  while (impl_->reader->take_next_sample(&s.data, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    s.receive_wall_ns = wall_ns();
    s.receive_monotonic_ns = monotonic_ns();
    out.push_back(s);
    ++n;
  }
  return n;
}

template <typename T>
WriterStatus Reader<T>::writers() const {
  impl_->refresh();
  return impl_->status;
}

template <typename T>
void* Reader<T>::native_condition() {
  return &impl_->reader->get_statuscondition();
}

// ---------------------------------------------------------------------------------------------
// WaitSet.

struct WaitSet::Impl {
  fdds::WaitSet waitset;
};

WaitSet::WaitSet() : impl_(std::make_unique<Impl>()) {}
WaitSet::~WaitSet() = default;

void WaitSet::attach(ReaderBase& reader) {
  impl_->waitset.attach_condition(*static_cast<fdds::Condition*>(reader.native_condition()));
}

bool WaitSet::wait(std::chrono::nanoseconds timeout) {
  fdds::ConditionSeq active;
  const auto ns = timeout.count();
  const eprosima::fastrtps::Duration_t d(static_cast<std::int32_t>(ns / 1000000000),
                                         static_cast<std::uint32_t>(ns % 1000000000));
  return impl_->waitset.wait(active, d) == ReturnCode_t::RETCODE_OK && !active.empty();
}

// ---------------------------------------------------------------------------------------------
// Sizes and instantiations.

template <typename T>
std::size_t serialized_size(const T& sample) {
  return T::getCdrSerializedSize(sample) + 4;  // + encapsulation header
}

template <typename T>
std::string to_cdr(const T& sample) {
  // One type support per thread: constructing one costs milliseconds for the large types.
  static thread_local typename PubSubOf<T>::type support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      support.getSerializedSizeProvider(const_cast<T*>(&sample))());
  if (!support.serialize(const_cast<T*>(&sample), &payload)) {
    throw std::runtime_error(std::string("cannot serialize a ") + support.getName());
  }
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

template <typename T>
bool from_cdr(const std::string& cdr, T& sample) {
  if (cdr.size() < 4 || cdr.size() > std::numeric_limits<std::uint32_t>::max()) return false;
  static thread_local typename PubSubOf<T>::type support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
  std::memcpy(payload.data, cdr.data(), cdr.size());
  payload.length = static_cast<std::uint32_t>(cdr.size());
  try {
    return support.deserialize(&payload, &sample);
  } catch (const std::exception&) {
    return false;  // Fast CDR throws NotEnoughMemoryException on a short buffer
  }
}

#define SAEGT_INSTANTIATE(Name)                                             \
  template class Writer<msg::Name>;                                         \
  template class Reader<msg::Name>;                                         \
  template std::size_t serialized_size<msg::Name>(const msg::Name& sample); \
  template std::string to_cdr<msg::Name>(const msg::Name& sample);          \
  template bool from_cdr<msg::Name>(const std::string& cdr, msg::Name& sample);
SAEGT_FOR_EACH_MSG(SAEGT_INSTANTIATE)
#undef SAEGT_INSTANTIATE

}  // namespace saegt::transport
