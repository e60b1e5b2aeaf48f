// The DDS-Security keystore of a Gust process (scripts/security writes it; docs/security.md):
//   DIR/ca.pem                        identity CA and permissions CA (ECDSA P-256)
//   DIR/governance.p7s                the domain rules, S/MIME signed by the CA
//   DIR/<identity>/cert.pem, key.pem  the identity's certificate (signed by the CA), its key
//   DIR/<identity>/permissions.p7s    what it may publish and subscribe, signed by the CA
// check_keystore() tells what is wrong before Fast DDS loads it (Fast DDS 2.9 only fails
// to create the participant, without a reason): a file missing, unreadable or not of
// its kind, a certificate not signed by the CA, not yet valid or expired, a key that is
// not the certificate's, a governance or permissions file whose signature does not
// verify against the CA (changed after signing, or signed by another CA).
#pragma once

#include <string>

#include "gust/core/config.hpp"

namespace gust {

// A keystore that cannot be used; the message names the file and the problem.
class SecurityError : public ConfigError {
 public:
  using ConfigError::ConfigError;
};

struct KeystoreFiles {
  std::string ca;
  std::string governance;
  std::string certificate;
  std::string private_key;
  std::string permissions;
};

KeystoreFiles keystore_files(const std::string& dir, const std::string& identity);

// Throws SecurityError naming the first file that is not usable and why.
void check_keystore(const std::string& dir, const std::string& identity);

}  // namespace gust
