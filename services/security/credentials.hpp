#pragma once
/// @file
/// DDS Security credentials of a mission (OMG DDS Security 1.1 builtin plugins, as Fast DDS 2.9
/// implements them), made and checked with OpenSSL 3 from Debian. No DDS header here: the
/// transport only receives the file paths.
///
/// A credentials directory (made by `saegt security init DIR`, or per run by `saegt launch`):
///
///     DIR/identity_ca.pem              identity CA certificate (ECDSA P-256, self-signed)
///     DIR/permissions_ca.pem           permissions CA certificate (ECDSA P-256, self-signed)
///     DIR/governance.p7s               governance document, S/MIME-signed by the permissions CA
///     DIR/identities.json              the identities and their roles (what `issue` re-signs)
///     DIR/<name>/cert.pem              identity certificate, signed by the identity CA
///     DIR/<name>/key.pem               its private key (mode 0600)
///     DIR/<name>/permissions.p7s       its grants, S/MIME-signed by the permissions CA
///     DIR/private/*.key.pem            the two CA keys (mode 0600, never distributed)
///
/// Identities: `sim` (the simulator), one per scout agent id and per rover agent id (default
/// `scout` and `rover`), and `gs` (ground station). Who may write what is fixed by the role (see
/// docs/security.md): a scout writes only its own certificate, map, frontier, subgoal, command,
/// status and events; the sim writes states, measurements, histories and the goal; a rover writes
/// its plan, command, status and events; the ground station writes nothing. Every identity may
/// read every `saegt/` topic.

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace saegt::security {

using TimePoint = std::chrono::system_clock::time_point;

/// What an identity may do.
enum class Role { kSim, kScout, kRover, kGroundStation };
/// "sim", "scout", "rover", "gs".
std::string to_string(Role role);

/// One participant's identity: its name (file names, certificate CN) and role.
struct Identity {
  std::string name;
  Role role = Role::kGroundStation;
};

/// The name of the simulator's and of the ground station's identities.
inline const std::string kSimIdentity = "sim";
inline const std::string kGroundStationIdentity = "gs";

/// Options of `init`. Validated by init (ConfigError naming the option).
struct InitOptions {
  std::vector<std::string> scouts{"scout"};  ///< scout agent ids, each an identity
  std::vector<std::string> rovers{"rover"};  ///< rover agent ids, each an identity
  /// Validity of every certificate and grant: [not_before, not_after]. Default (unset): from one
  /// hour ago (clock skew between hosts) for `days` days.
  std::optional<TimePoint> not_before;
  int days = 365;
  std::string organisation = "SAEGT mission";  ///< O= of every subject (plaintext in discovery)
  bool force = false;                          ///< replace an existing credentials directory
};

/// Makes a complete credentials directory (see the file comment): two CAs, the governance, and
/// an identity certificate, key and permissions document per identity. Written into a temporary
/// sibling and renamed, so DIR is either complete or untouched. About 10 ms (P-256 keys).
/// @throws core::ConfigError for bad options, an agent id that is not [A-Za-z0-9_-]{1,64} or
///         repeats or is `sim`/`gs`, or an existing DIR without `force`.
/// @throws std::runtime_error when OpenSSL or the file system fails (naming the file).
void init(const std::string& dir, const InitOptions& options);

/// Re-issues one identity's certificate and key from DIR's identity CA with the validity
/// [not_before, not_after] (certificate renewal; tests make expired and not-yet-valid ones). The
/// permissions document is re-signed with the same grants.
/// @throws core::ConfigError naming the file when DIR has no such identity or no CA keys.
void issue(const std::string& dir, const std::string& name, TimePoint not_before,
           TimePoint not_after);

/// The identities of a credentials directory (from DIR/identities.json).
/// @throws core::ConfigError naming the file when it is missing or malformed.
std::vector<Identity> identities(const std::string& dir);

/// The absolute paths one participant hands to the DDS Security plugins.
struct Credentials {
  std::string identity;  ///< identity name
  std::string identity_ca, permissions_ca, governance;
  std::string certificate, private_key, permissions;
};

/// The paths of identity `name` in DIR (no check: see verify()).
Credentials credentials_of(const std::string& dir, const std::string& name);

/// Checks everything Fast DDS would check, and more, with one-line reasons, so that a bad
/// credential stops a process before it starts instead of leaving it silently alone on the wire:
///  - every file exists and parses (PEM certificates, PEM key, S/MIME documents);
///  - both CAs are self-signed CA certificates valid at `now`;
///  - the identity certificate is signed by the identity CA (not "another CA"), valid at `now`
///    (not expired, not yet valid), and its key is the private key's;
///  - governance and permissions are signed by the permissions CA (not altered);
///  - the permissions grant the certificate's subject, and their validity covers `now`.
/// @throws core::ConfigError "<file>: got <what is wrong>, expected <what is needed>".
void verify(const Credentials& credentials, TimePoint now = std::chrono::system_clock::now());

/// The certificate's subject in RFC 2253 order (as the permissions document names it).
/// @throws core::ConfigError naming the file when it is not a PEM certificate.
std::string subject_of(const std::string& certificate_file);

/// The first six bytes of the GUID prefix that DDS Security (PKI-DH) gives a participant with this
/// certificate, "xx.xx.xx.xx.xx.xx" as Fast DDS prints GUIDs: 0x80 | the first 47 bits of the
/// SHA-256 of the subject. It names an identity in DDS logs and refusal events. Of two
/// participants the one with the lower prefix sends the handshake request; `init` and `issue`
/// choose each subject (its dnQualifier) so that prefixes sort ground station < rover < scout <
/// sim, the order in which roles usually join a mission (see docs/security.md).
/// @throws core::ConfigError naming the file when it is not a PEM certificate.
std::string guid_prefix_of(const std::string& certificate_file);

/// Signs `text` with S/MIME (`openssl smime -sign -text` form: multipart/signed, detached, SHA-256)
/// with the certificate and key in the given PEM files and writes it to `out_file`.
/// @throws std::runtime_error naming the file when it fails.
void sign_document(const std::string& text, const std::string& signer_certificate_file,
                   const std::string& signer_key_file, const std::string& out_file);

/// The governance document every identity of a mission shares (XML text; see docs/security.md).
std::string governance_xml();
/// The permissions document of one identity (XML text): its grant for `subject` with validity
/// [not_before, not_after] and default DENY.
std::string permissions_xml(const Identity& identity, const std::string& subject,
                            TimePoint not_before, TimePoint not_after);

}  // namespace saegt::security
