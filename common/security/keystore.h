// A DDS-Security keystore, as tools/make-certs writes it (common/security/README.md):
//
//   DIR/identity_ca.cert.pem     the CA that signs every identity
//   DIR/permissions_ca.cert.pem  the CA that signs governance and permissions
//   DIR/governance.p7s           which topics are protected, and how
//   DIR/enclaves/NAME/           one participant's identity: cert.pem, key.pem,
//                                permissions.p7s (what it may publish and read)
//
// Fast DDS 2.9 refuses most faults of these files without saying which file
// or why: an expired grant, a tampered or foreign-signed permissions file, a
// grant for another subject all make participant creation fail with at most
// a generic line. LoadEnclave checks each of them first and says which.
// No DDS here: the transport turns an Enclave into its vendor's properties.
#pragma once

#include <ctime>
#include <string>
#include <vector>

namespace shoal::security {

struct Enclave {
  std::string keystore;  // absolute
  std::string name;      // "robot-3"
  // Absolute paths of the six files a secure participant loads.
  std::string identity_ca, identity_certificate, private_key;
  std::string permissions_ca, governance, permissions;
  std::string subject;      // the certificate's subject, RFC 2253 ("CN=robot-3,O=Shoal,C=NO")
  std::time_t not_after{};  // the grant's end (its validity is local time)
};

// Throws std::runtime_error with one line naming the file and what is wrong:
// a missing keystore or enclave (listing the enclaves there are), an
// unreadable or mismatched key, a certificate or signed document not from
// the keystore's CA (tampered or foreign-signed), a grant for another
// subject, or a grant outside its validity at `now`.
Enclave LoadEnclave(const std::string& keystore, const std::string& name, std::time_t now);

// Returns `keystore` if it is a folder; else throws std::invalid_argument
// "WHERE: security: no such keystore folder KEYSTORE (tools/make-certs makes
// one)", `where` naming the setting that gave it (a scenario's field).
const std::string& CheckKeystoreFolder(const std::string& keystore, const std::string& where);

// The enclaves a keystore holds, sorted.
std::vector<std::string> EnclaveNames(const std::string& keystore);

// The signed text of an S/MIME document (governance or permissions), after
// checking its signature against `ca_file`. Throws naming `file`.
std::string VerifiedContent(const std::string& file, const std::string& ca_file);

// "2027-01-31T12:00:00" read in the local time zone, as Fast DDS 2.9 reads a
// grant's validity (a trailing Z is ignored there, so here too). Throws
// std::invalid_argument naming the text.
std::time_t ParseLocalTime(const std::string& text);

}  // namespace shoal::security
