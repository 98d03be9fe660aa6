// Credentials with the OpenSSL 3 C API: P-256 keys, X.509 certificates, S/MIME (PKCS#7) signing
// and verification. Every OpenSSL object is owned by a unique_ptr with its free function.
#include "credentials.hpp"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "saegt/core/error.hpp"

namespace saegt::security {

namespace fs = std::filesystem;
using core::ConfigError;

namespace {

template <typename T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using Ext = std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION, X509_EXTENSION_free>>;
using Bignum = std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>>;

// The first OpenSSL error of this thread as text (and the queue cleared).
std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("security: " + what + " (" + openssl_error() + ")");
}

std::string iso_utc(TimePoint t) {
  const std::time_t s = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  SAEGT_THROW_UNLESS(static_cast<bool>(f), path, "no readable file", "a file of the credentials");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_text(const fs::path& path, const std::string& text, bool secret) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error("security: " + path.string() + ": cannot write");
  f << text;
  f.close();
  if (!f) throw std::runtime_error("security: " + path.string() + ": cannot write");
  if (secret) fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write);
}

Bio memory_bio() {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b) fail("BIO_new");
  return b;
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

Key new_key() {
  Key k(EVP_PKEY_Q_keygen(nullptr, nullptr, "EC", "P-256"));
  if (!k) fail("P-256 key generation");
  return k;
}

std::string key_pem(EVP_PKEY* key) {
  Bio b = memory_bio();
  if (PEM_write_bio_PrivateKey(b.get(), key, nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    fail("writing a private key");
  }
  return bio_text(b.get());
}

std::string cert_pem(X509* cert) {
  Bio b = memory_bio();
  if (PEM_write_bio_X509(b.get(), cert) != 1) fail("writing a certificate");
  return bio_text(b.get());
}

Cert load_cert(const std::string& path) {
  const std::string text = read_text(path);
  Bio b(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  ERR_clear_error();
  SAEGT_THROW_UNLESS(c != nullptr, path, "no PEM certificate", "a PEM X.509 certificate");
  return c;
}

Key load_key(const std::string& path) {
  const std::string text = read_text(path);
  Bio b(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  ERR_clear_error();
  SAEGT_THROW_UNLESS(k != nullptr, path, "no PEM private key", "an unencrypted PEM private key");
  return k;
}

std::string name_rfc2253(const X509_NAME* name) {
  Bio b = memory_bio();
  X509_NAME_print_ex(b.get(), name, 0, XN_FLAG_RFC2253);
  return bio_text(b.get());
}

void add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  Ext e(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value));
  if (!e || X509_add_ext(cert, e.get(), -1) != 1) fail(std::string("extension ") + value);
}

// CN=<cn>,O=<organisation>, with dnQualifier=<q> after CN when q >= 0. Added in reverse of
// RFC 2253 order, which lists the last RDN first.
void fill_name(X509_NAME* name, const std::string& cn, const std::string& organisation, int q) {
  const auto add = [name](const char* field, const std::string& value) {
    X509_NAME_add_entry_by_txt(name, field, MBSTRING_UTF8,
                               reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1, 0);
  };
  add("O", organisation);
  add("CN", cn);
  if (q >= 0) add("dnQualifier", std::to_string(q));
}

// Fast DDS (PKI-DH) derives the first 47 bits of a secure participant's GUID prefix from the
// SHA-256 of its certificate subject: byte 0 is 0x80 | (digest[0] >> 1). Of two participants the
// one with the lower GUID sends the handshake request, on discovering the other. A request that
// arrives before its receiver has discovered the sender is dropped, and Fast DDS 2.9 resends it
// only after 1 s (500 ms, doubled once the request is sent). A participant that joins late is
// discovered by the others at once (its own announcements) but discovers them a little later, so
// it must be the one that sends the request: subjects are chosen so that keys sort by how late
// the role usually joins, ground station < rover < scout < sim (the top two digest bits).
int handshake_rank(Role role) {
  switch (role) {
    case Role::kGroundStation:
      return 0;
    case Role::kRover:
      return 1;
    case Role::kScout:
      return 2;
    case Role::kSim:
      return 3;
  }
  return 0;
}

// The first six bytes of the GUID prefix PKI-DH derives from `name`: 0x80 | the first 47 bits of
// its SHA-256 (Fast DDS 2.9, PKIDH.cpp adjust_participant_key).
std::array<unsigned char, 6> participant_prefix(const X509_NAME* name) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (X509_NAME_digest(name, EVP_sha256(), md, &length) != 1 || length < 6) {
    fail("subject digest");
  }
  std::array<unsigned char, 6> p{};
  p[0] = static_cast<unsigned char>(0x80 | (md[0] >> 1));
  for (int i = 1; i < 6; ++i) p[i] = static_cast<unsigned char>((md[i - 1] << 7) | (md[i] >> 1));
  return p;
}

// The first dnQualifier that puts `role`'s prefix in the band of its handshake rank (the two bits
// after the fixed top bit): 4 tries on average, microseconds each.
int ranked_qualifier(const std::string& cn, const std::string& organisation, Role role) {
  for (int q = 0;; ++q) {
    std::unique_ptr<X509_NAME, decltype(&X509_NAME_free)> name(X509_NAME_new(), X509_NAME_free);
    if (!name) fail("X509_NAME_new");
    fill_name(name.get(), cn, organisation, q);
    if (((participant_prefix(name.get())[0] >> 5) & 3) == handshake_rank(role)) return q;
  }
}

// A certificate for `key` with the subject of fill_name(cn, organisation, qualifier), signed by
// (issuer, issuer_key), or self-signed when issuer is null. A CA may sign certificates and S/MIME
// documents; an identity signs (the PKI-DH handshake) and agrees keys.
Cert make_cert(EVP_PKEY* key, const std::string& cn, const std::string& organisation, int qualifier,
               bool ca, X509* issuer, EVP_PKEY* issuer_key, TimePoint not_before,
               TimePoint not_after) {
  Cert c(X509_new());
  if (!c) fail("X509_new");
  X509_set_version(c.get(), 2);
  Bignum serial(BN_new());
  if (!serial || BN_rand(serial.get(), 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) != 1 ||
      BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(c.get())) == nullptr) {
    fail("serial number");
  }
  if (ASN1_TIME_set(X509_getm_notBefore(c.get()),
                    std::chrono::system_clock::to_time_t(not_before)) == nullptr ||
      ASN1_TIME_set(X509_getm_notAfter(c.get()), std::chrono::system_clock::to_time_t(not_after)) ==
          nullptr) {
    fail("validity");
  }
  X509_NAME* name = X509_get_subject_name(c.get());
  fill_name(name, cn, organisation, qualifier);
  X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : name);
  if (X509_set_pubkey(c.get(), key) != 1) fail("public key");
  X509* signer = issuer ? issuer : c.get();
  if (ca) {
    add_ext(c.get(), signer, NID_basic_constraints, "critical,CA:TRUE");
    add_ext(c.get(), signer, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_ext(c.get(), signer, NID_basic_constraints, "critical,CA:FALSE");
    add_ext(c.get(), signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  add_ext(c.get(), signer, NID_subject_key_identifier, "hash");
  add_ext(c.get(), signer, NID_authority_key_identifier, "keyid:always");
  if (X509_sign(c.get(), issuer_key ? issuer_key : key, EVP_sha256()) <= 0) fail("signing " + cn);
  return c;
}

void sign_with(const std::string& text, X509* cert, EVP_PKEY* key, const fs::path& out) {
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Pkcs7 p7(PKCS7_sign(cert, key, nullptr, in.get(), flags));
  if (!p7) fail("S/MIME signing of " + out.string());
  Bio mime = memory_bio();
  if (SMIME_write_PKCS7(mime.get(), p7.get(), in.get(), flags) != 1) {
    fail("S/MIME writing of " + out.string());
  }
  write_text(out, bio_text(mime.get()), false);
}

// The signed content of an S/MIME document, or a ConfigError naming the file.
std::string verified_content(const std::string& path, X509* ca, const std::string& ca_path) {
  const std::string text = read_text(path);
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  BIO* content_raw = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content_raw));
  Bio content(content_raw);
  ERR_clear_error();
  SAEGT_THROW_UNLESS(p7 != nullptr, path, "no S/MIME document",
                     "a document signed with `openssl smime -sign -text`");
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out = memory_bio();
  // The signer is the permissions CA itself; its validity is checked by verify().
  const int ok = PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(),
                              PKCS7_TEXT | PKCS7_NOCHAIN);
  const std::string why = ok == 1 ? "" : openssl_error();
  SAEGT_THROW_UNLESS(ok == 1, path, "a signature that does not verify (" + why + ")",
                     "a document signed by the permissions CA " + ca_path + " and not altered");
  return bio_text(out.get());
}

TimePoint asn1_time(const ASN1_TIME* t) {
  std::tm tm{};
  ASN1_TIME_to_tm(t, &tm);
  return std::chrono::system_clock::from_time_t(timegm(&tm));
}

// ConfigError unless `cert` is valid at `now`.
void check_validity(X509* cert, const std::string& path, TimePoint now) {
  const TimePoint from = asn1_time(X509_get0_notBefore(cert));
  const TimePoint until = asn1_time(X509_get0_notAfter(cert));
  SAEGT_THROW_UNLESS(now >= from, path,
                     "a certificate not yet valid (valid from " + iso_utc(from) + " UTC)",
                     "one valid now (" + iso_utc(now) + " UTC)");
  SAEGT_THROW_UNLESS(now <= until, path, "a certificate that expired on " + iso_utc(until) + " UTC",
                     "one valid now (" + iso_utc(now) +
                         " UTC); renew it with `saegt security "
                         "issue`");
}

void check_ca(X509* ca, const std::string& path, TimePoint now) {
  Key pub(X509_get_pubkey(ca));
  SAEGT_THROW_UNLESS(X509_check_ca(ca) == 1 && pub && X509_verify(ca, pub.get()) == 1, path,
                     "a certificate that is not a self-signed CA", "a self-signed CA certificate");
  ERR_clear_error();
  check_validity(ca, path, now);
}

std::string between(const std::string& text, const std::string& open, const std::string& close) {
  const auto a = text.find(open);
  if (a == std::string::npos) return "";
  const auto b = text.find(close, a + open.size());
  if (b == std::string::npos) return "";
  return text.substr(a + open.size(), b - a - open.size());
}

TimePoint parse_iso(const std::string& s) {
  std::tm tm{};
  std::istringstream in(s);
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (in.fail()) return TimePoint::min();
  return std::chrono::system_clock::from_time_t(timegm(&tm));
}

std::vector<std::string> publish_topics(const Identity& id) {
  const std::string a = "saegt/" + id.name + "/";
  switch (id.role) {
    case Role::kSim:
      return {"saegt/*/state",      "saegt/*/measurement", "saegt/*/history",
              "saegt/mission/goal", "saegt/sim/status",    "saegt/sim/events"};
    case Role::kScout:
      return {a + "safe_region", a + "safe_region_delta", a + "map",    a + "frontier",
              a + "subgoal",     a + "cmd_vel",           a + "status", a + "events"};
    case Role::kRover:
      return {a + "plan", a + "cmd_vel", a + "status", a + "events"};
    case Role::kGroundStation:
      return {};
  }
  return {};
}

Role role_from(const std::string& s, const std::string& file) {
  for (Role r : {Role::kSim, Role::kScout, Role::kRover, Role::kGroundStation}) {
    if (to_string(r) == s) return r;
  }
  throw ConfigError(file, "role '" + s + "'", "one of sim, scout, rover, gs");
}

const std::regex kAgentId("[A-Za-z0-9_-]{1,64}");

struct CaPair {
  Cert cert;
  Key key;
};

void write_identity(const fs::path& root, const Identity& id, const std::string& organisation,
                    const CaPair& identity_ca, const CaPair& permissions_ca, TimePoint from,
                    TimePoint until) {
  const fs::path d = root / id.name;
  fs::create_directories(d);
  Key key = new_key();
  Cert cert =
      make_cert(key.get(), id.name, organisation, ranked_qualifier(id.name, organisation, id.role),
                false, identity_ca.cert.get(), identity_ca.key.get(), from, until);
  write_text(d / "key.pem", key_pem(key.get()), true);
  write_text(d / "cert.pem", cert_pem(cert.get()), false);
  const std::string subject = name_rfc2253(X509_get_subject_name(cert.get()));
  sign_with(permissions_xml(id, subject, from, until), permissions_ca.cert.get(),
            permissions_ca.key.get(), d / "permissions.p7s");
}

}  // namespace

std::string to_string(Role role) {
  switch (role) {
    case Role::kSim:
      return "sim";
    case Role::kScout:
      return "scout";
    case Role::kRover:
      return "rover";
    case Role::kGroundStation:
      return "gs";
  }
  return "gs";
}

std::string governance_xml() {
  // One domain rule for every domain id Fast DDS accepts. The reasons are in docs/security.md:
  // every RTPS message encrypted and authenticated (so no mission id, state or command is
  // readable on the wire), certificates and maps encrypted once more end to end (payload
  // protection, which survives any relay), every endpoint under access control.
  auto rule = [](const char* topics, const char* data) {
    return std::string(R"(        <topic_rule>
          <topic_expression>)") +
           topics + R"(</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>)" +
           data + R"(</data_protection_kind>
        </topic_rule>
)";
  };
  return std::string(R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
)") + rule("saegt/*/safe_region", "ENCRYPT") +
         rule("saegt/*/safe_region_delta", "ENCRYPT") + rule("saegt/*/map", "ENCRYPT") +
         rule("*", "NONE") + R"(      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string permissions_xml(const Identity& id, const std::string& subject, TimePoint not_before,
                            TimePoint not_after) {
  std::ostringstream x;
  x << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")"
    << id.name << "_" << to_string(id.role) << R"(">
      <subject_name>)"
    << subject << R"(</subject_name>
      <validity>
        <not_before>)"
    << iso_utc(not_before) << R"(</not_before>
        <not_after>)"
    << iso_utc(not_after) << R"(</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>0</min><max>232</max></id_range>
        </domains>
)";
  const auto topics = publish_topics(id);
  if (!topics.empty()) {
    x << "        <publish>\n          <topics>\n";
    for (const auto& t : topics) x << "            <topic>" << t << "</topic>\n";
    x << "          </topics>\n        </publish>\n";
  }
  x << R"(        <subscribe>
          <topics>
            <topic>saegt/*</topic>
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return x.str();
}

void sign_document(const std::string& text, const std::string& signer_certificate_file,
                   const std::string& signer_key_file, const std::string& out_file) {
  Cert c = load_cert(signer_certificate_file);
  Key k = load_key(signer_key_file);
  sign_with(text, c.get(), k.get(), out_file);
}

std::string subject_of(const std::string& certificate_file) {
  Cert c = load_cert(certificate_file);
  return name_rfc2253(X509_get_subject_name(c.get()));
}

std::string guid_prefix_of(const std::string& certificate_file) {
  Cert c = load_cert(certificate_file);
  const auto p = participant_prefix(X509_get_subject_name(c.get()));
  std::ostringstream out;
  out << std::hex << std::setfill('0');
  for (std::size_t i = 0; i < p.size(); ++i) out << (i ? "." : "") << std::setw(2) << int(p[i]);
  return out.str();
}

void init(const std::string& dir, const InitOptions& o) {
  SAEGT_THROW_UNLESS(!dir.empty(), "DIR", "\"\"", "a directory for the credentials");
  SAEGT_THROW_UNLESS(o.days >= 1 && o.days <= 36500, "--days", std::to_string(o.days),
                     "an integer in [1, 36500]");
  SAEGT_THROW_UNLESS(!o.scouts.empty(), "--scout", "none", "at least one scout agent id");
  std::set<std::string> names{kSimIdentity, kGroundStationIdentity};
  std::vector<Identity> ids{{kSimIdentity, Role::kSim}};
  auto add = [&](const std::string& name, Role role, const char* option) {
    SAEGT_THROW_UNLESS(std::regex_match(name, kAgentId), option, "'" + name + "'",
                       "an agent id of 1-64 characters [A-Za-z0-9_-]");
    SAEGT_THROW_UNLESS(names.insert(name).second, option, "'" + name + "'",
                       "an agent id that is not sim, gs or another agent's");
    ids.push_back({name, role});
  };
  for (const auto& s : o.scouts) add(s, Role::kScout, "--scout");
  for (const auto& r : o.rovers) add(r, Role::kRover, "--rover");
  ids.push_back({kGroundStationIdentity, Role::kGroundStation});

  const fs::path root = fs::absolute(dir);
  std::error_code ec;
  const bool exists = fs::exists(root, ec);
  SAEGT_THROW_UNLESS(!exists || o.force || fs::is_empty(root, ec), "DIR",
                     "'" + root.string() + "' (exists and is not empty)",
                     "a new directory (or --force to replace it)");
  const fs::path tmp =
      root.parent_path() / ("." + root.filename().string() + ".tmp" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp / "private");
  fs::permissions(tmp / "private", fs::perms::owner_all);
  try {
    const TimePoint now = std::chrono::system_clock::now();
    const TimePoint from = o.not_before.value_or(now - std::chrono::hours(1));
    const TimePoint until = from + std::chrono::hours(24) * o.days;
    CaPair identity_ca{nullptr, new_key()};
    identity_ca.cert = make_cert(identity_ca.key.get(), "SAEGT identity CA", o.organisation, -1,
                                 true, nullptr, nullptr, from, until);
    CaPair permissions_ca{nullptr, new_key()};
    permissions_ca.cert = make_cert(permissions_ca.key.get(), "SAEGT permissions CA",
                                    o.organisation, -1, true, nullptr, nullptr, from, until);
    write_text(tmp / "identity_ca.pem", cert_pem(identity_ca.cert.get()), false);
    write_text(tmp / "permissions_ca.pem", cert_pem(permissions_ca.cert.get()), false);
    write_text(tmp / "private" / "identity_ca.key.pem", key_pem(identity_ca.key.get()), true);
    write_text(tmp / "private" / "permissions_ca.key.pem", key_pem(permissions_ca.key.get()), true);
    sign_with(governance_xml(), permissions_ca.cert.get(), permissions_ca.key.get(),
              tmp / "governance.p7s");
    nlohmann::json manifest = {{"format", "saegt-security 1"},
                               {"organisation", o.organisation},
                               {"identities", nlohmann::json::array()}};
    for (const auto& id : ids) {
      write_identity(tmp, id, o.organisation, identity_ca, permissions_ca, from, until);
      manifest["identities"].push_back({{"name", id.name}, {"role", to_string(id.role)}});
    }
    write_text(tmp / "identities.json", manifest.dump(2) + "\n", false);
    fs::remove_all(root);
    fs::create_directories(root.parent_path());
    fs::rename(tmp, root);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

std::vector<Identity> identities(const std::string& dir) {
  const std::string file = (fs::path(dir) / "identities.json").string();
  std::ifstream f(file);
  SAEGT_THROW_UNLESS(static_cast<bool>(f), file, "no readable file",
                     "a credentials directory made by `saegt security init`");
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  SAEGT_THROW_UNLESS(j.is_object() && j.contains("identities") && j["identities"].is_array(), file,
                     "no identities list", "the manifest `saegt security init` writes");
  std::vector<Identity> out;
  for (const auto& e : j["identities"]) {
    SAEGT_THROW_UNLESS(e.is_object() && e.contains("name") && e["name"].is_string() &&
                           e.contains("role") && e["role"].is_string(),
                       file, e.dump(), "identities of {\"name\", \"role\"}");
    out.push_back({e["name"].get<std::string>(), role_from(e["role"].get<std::string>(), file)});
  }
  return out;
}

void issue(const std::string& dir, const std::string& name, TimePoint not_before,
           TimePoint not_after) {
  const fs::path root = fs::absolute(dir);
  std::optional<Identity> id;
  for (const auto& i : identities(dir)) {
    if (i.name == name) id = i;
  }
  SAEGT_THROW_UNLESS(id.has_value(), "NAME", "'" + name + "'",
                     "an identity of " + (root / "identities.json").string());
  SAEGT_THROW_UNLESS(not_before < not_after, "--not-after", iso_utc(not_after),
                     "a time after --not-before (" + iso_utc(not_before) + ")");
  const std::string manifest = read_text((root / "identities.json").string());
  const std::string organisation =
      nlohmann::json::parse(manifest).value("organisation", std::string("SAEGT mission"));
  const CaPair identity_ca{load_cert((root / "identity_ca.pem").string()),
                           load_key((root / "private" / "identity_ca.key.pem").string())};
  const CaPair permissions_ca{load_cert((root / "permissions_ca.pem").string()),
                              load_key((root / "private" / "permissions_ca.key.pem").string())};
  write_identity(root, *id, organisation, identity_ca, permissions_ca, not_before, not_after);
}

Credentials credentials_of(const std::string& dir, const std::string& name) {
  const fs::path root = fs::absolute(dir);
  Credentials c;
  c.identity = name;
  c.identity_ca = (root / "identity_ca.pem").string();
  c.permissions_ca = (root / "permissions_ca.pem").string();
  c.governance = (root / "governance.p7s").string();
  c.certificate = (root / name / "cert.pem").string();
  c.private_key = (root / name / "key.pem").string();
  c.permissions = (root / name / "permissions.p7s").string();
  return c;
}

void verify(const Credentials& c, TimePoint now) {
  for (const std::string* f : {&c.identity_ca, &c.permissions_ca, &c.governance, &c.certificate,
                               &c.private_key, &c.permissions}) {
    SAEGT_THROW_UNLESS(
        fs::is_regular_file(*f), *f, "no such file",
        "the credentials of identity '" + c.identity + "' (make them with `saegt security init`)");
  }
  Cert identity_ca = load_cert(c.identity_ca);
  check_ca(identity_ca.get(), c.identity_ca, now);
  Cert permissions_ca = load_cert(c.permissions_ca);
  check_ca(permissions_ca.get(), c.permissions_ca, now);

  Cert cert = load_cert(c.certificate);
  Key ca_pub(X509_get_pubkey(identity_ca.get()));
  const bool signed_by_ca = X509_NAME_cmp(X509_get_issuer_name(cert.get()),
                                          X509_get_subject_name(identity_ca.get())) == 0 &&
                            X509_verify(cert.get(), ca_pub.get()) == 1;
  ERR_clear_error();
  SAEGT_THROW_UNLESS(signed_by_ca, c.certificate,
                     "a certificate signed by another CA (issuer " +
                         name_rfc2253(X509_get_issuer_name(cert.get())) + ")",
                     "one signed by the identity CA " + c.identity_ca);
  check_validity(cert.get(), c.certificate, now);
  Key key = load_key(c.private_key);
  SAEGT_THROW_UNLESS(X509_check_private_key(cert.get(), key.get()) == 1, c.private_key,
                     "a key that is not the certificate's", "the private key of " + c.certificate);
  ERR_clear_error();

  const std::string governance =
      verified_content(c.governance, permissions_ca.get(), c.permissions_ca);
  SAEGT_THROW_UNLESS(governance.find("<domain_access_rules>") != std::string::npos, c.governance,
                     "no <domain_access_rules>", "a DDS Security governance document");
  const std::string permissions =
      verified_content(c.permissions, permissions_ca.get(), c.permissions_ca);
  const std::string subject = name_rfc2253(X509_get_subject_name(cert.get()));
  const std::string granted = between(permissions, "<subject_name>", "</subject_name>");
  SAEGT_THROW_UNLESS(granted == subject, c.permissions, "a grant for '" + granted + "'",
                     "a grant for the certificate's subject '" + subject + "'");
  const TimePoint from = parse_iso(between(permissions, "<not_before>", "</not_before>"));
  const TimePoint until = parse_iso(between(permissions, "<not_after>", "</not_after>"));
  SAEGT_THROW_UNLESS(
      from != TimePoint::min() && until != TimePoint::min() && from <= now && now <= until,
      c.permissions, "a grant valid from " + iso_utc(from) + " to " + iso_utc(until) + " UTC",
      "one valid now (" + iso_utc(now) + " UTC)");
}

}  // namespace saegt::security
