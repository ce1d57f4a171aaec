// A team's credentials (docs/api.md, "Trust model"; docs/operator-guide.md, "Credentials"): a
// certificate authority, the rover's server certificate and one client certificate per person or
// tool, with the role in the subject's OU (observer, operator, supervisor) and the name in its
// CN; and bearer tokens for tools that cannot hold a certificate. OpenSSL's own key and
// certificate builders (ECDSA P-256, SHA-256); nothing is written over an existing file.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "common/api/identity.hpp"
#include "common/core/error.hpp"

namespace terramesh::ground {

struct CertificateSpec {
  std::string common_name;  // the principal's name (at most 64 printable characters)
  std::string role;         // the OU: "observer", "operator", "supervisor"; "rover" for the server
  bool server = false;      // serverAuth (the rover) instead of clientAuth
  std::vector<std::string> dns;  // subjectAltName DNS entries (the rover's host names)
  std::vector<std::string> ips;  // subjectAltName IP entries
  std::chrono::system_clock::time_point not_before = std::chrono::system_clock::now();
  std::chrono::system_clock::time_point not_after =
      std::chrono::system_clock::now() + std::chrono::hours(24 * 365);
};

struct PemPair {
  std::string certificate;  // PEM
  std::string private_key;  // PEM (PKCS#8, unencrypted: files are written 0600)
};

// A self-signed CA certificate ("Terramesh team CA <name>").
Result<PemPair> MakeCertificateAuthority(const std::string& name, int valid_days);
// A certificate signed by the CA.
Result<PemPair> IssueCertificate(const PemPair& ca, const CertificateSpec& spec);

struct CertsInitOptions {
  std::string dir;
  std::string team = "terramesh";
  std::vector<std::string> rover_hosts;  // besides localhost, 127.0.0.1 and ::1
  std::vector<std::string> operators{"operator"}, observers{"observer"}, supervisors;
  int valid_days = 365;
};

struct WrittenFile {
  std::string path;
  std::string what;  // "team CA", "rover (server)", "operator alice", ...
};

// Makes DIR (0700) with ca.pem, ca.key, rover.pem, rover.key and NAME.pem / NAME.key for each
// person. AlreadyExists when DIR already holds a ca.pem (a team's CA is made once).
Result<std::vector<WrittenFile>> InitCertificates(const CertsInitOptions& options);

// Issues one more client certificate with the CA in DIR (DIR/NAME.pem and DIR/NAME.key).
Result<std::vector<WrittenFile>> IssueInto(const std::string& dir, const std::string& name,
                                           api::Role role, int valid_days);

struct TokenIssued {
  std::string token;   // 43 characters of URL-safe base64 (256 random bits)
  std::string sha256;  // what the rover's token file holds
};
// A random token for `name`; appends {name, role, sha256} to the rover's tokens file (created
// 0600 when missing) and writes the token itself to token_out (0600).
Result<TokenIssued> IssueToken(const std::string& name, api::Role role,
                               const std::string& tokens_file, const std::string& token_out);

}  // namespace terramesh::ground
