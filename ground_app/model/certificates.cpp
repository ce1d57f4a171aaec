#include "ground_app/model/certificates.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

namespace terramesh::ground {
namespace {

struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct CertFree {
  void operator()(X509* x) const { X509_free(x); }
};
struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct BnFree {
  void operator()(BIGNUM* b) const { BN_free(b); }
};
using KeyPtr = std::unique_ptr<EVP_PKEY, KeyFree>;
using CertPtr = std::unique_ptr<X509, CertFree>;

Error OpenSslError(const std::string& what) {
  return Internal(what + ": OpenSSL refused (" + std::to_string(ERR_get_error()) + ")");
}

// Names become file names and YAML scalars: letters, digits, '.', '_' and '-'.
Status CheckName(const std::string& name, const char* field) {
  if (name.empty() || name.size() > 64) {
    return InvalidArgument(std::string(field) + ": '" + name.substr(0, 80) +
                           "' (expected 1 to 64 characters)");
  }
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) {
      return InvalidArgument(std::string(field) + ": '" + name +
                             "' (letters, digits, '.', '_' and '-' only)");
    }
  }
  if (name == "ca" || name == "rover" || name.front() == '.' || name.front() == '-') {
    return InvalidArgument(std::string(field) + ": '" + name + "' is reserved");
  }
  return Status::Ok();
}

std::string ToPem(X509* cert) {
  std::unique_ptr<BIO, BioFree> bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(bio.get(), cert);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

std::string ToPem(EVP_PKEY* key) {
  std::unique_ptr<BIO, BioFree> bio(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(bio.get(), key, nullptr, nullptr, 0, nullptr, nullptr);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

Result<CertPtr> ParseCert(const std::string& pem) {
  std::unique_ptr<BIO, BioFree> bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  X509* x = PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr);
  if (x == nullptr) return InvalidArgument("not a PEM certificate");
  return CertPtr(x);
}

Result<KeyPtr> ParseKey(const std::string& pem) {
  std::unique_ptr<BIO, BioFree> bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  EVP_PKEY* k = PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr);
  if (k == nullptr) return InvalidArgument("not a PEM private key");
  return KeyPtr(k);
}

Status AddExtension(X509* cert, X509* issuer, int nid, const std::string& value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value.c_str());
  if (ext == nullptr) return OpenSslError("extension " + value);
  const int ok = X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
  if (ok != 1) return OpenSslError("extension " + value);
  return Status::Ok();
}

// A certificate over `key`, with its serial, validity and subject; signed later.
Result<CertPtr> NewCertificate(EVP_PKEY* key,
                               const std::vector<std::pair<std::string, std::string>>& subject,
                               std::chrono::system_clock::time_point not_before,
                               std::chrono::system_clock::time_point not_after) {
  CertPtr x(X509_new());
  if (!x || X509_set_version(x.get(), 2) != 1) return OpenSslError("X509_new");
  std::unique_ptr<BIGNUM, BnFree> serial(BN_new());
  if (BN_rand(serial.get(), 127, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) != 1 ||
      BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(x.get())) == nullptr) {
    return OpenSslError("serial");
  }
  if (ASN1_TIME_set(X509_getm_notBefore(x.get()),
                    std::chrono::system_clock::to_time_t(not_before)) == nullptr ||
      ASN1_TIME_set(X509_getm_notAfter(x.get()), std::chrono::system_clock::to_time_t(not_after)) ==
          nullptr) {
    return OpenSslError("validity");
  }
  X509_NAME* name = X509_get_subject_name(x.get());
  for (const auto& [field, value] : subject) {
    if (X509_NAME_add_entry_by_txt(name, field.c_str(), MBSTRING_UTF8,
                                   reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1,
                                   0) != 1) {
      return OpenSslError("subject " + field);
    }
  }
  if (X509_set_pubkey(x.get(), key) != 1) return OpenSslError("public key");
  return x;
}

Result<KeyPtr> NewKey() {
  KeyPtr key(EVP_EC_gen("P-256"));
  if (!key) return OpenSslError("P-256 key");
  return key;
}

// Writes `text` to a new file with `mode`; AlreadyExists when the file is there.
Status WriteNew(const std::string& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    if (errno == EEXIST) return AlreadyExists(path + ": exists (nothing is overwritten)");
    return FailedPrecondition(path + ": cannot create (" + std::strerror(errno) + ")");
  }
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) {
      ::close(fd);
      return FailedPrecondition(path + ": write failed (" + std::strerror(errno) + ")");
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) return FailedPrecondition(path + ": close failed");
  return Status::Ok();
}

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Status WritePair(const std::string& dir, const std::string& name, const PemPair& pair,
                 const std::string& what, std::vector<WrittenFile>& written) {
  const std::string cert = dir + "/" + name + ".pem", key = dir + "/" + name + ".key";
  TM_RETURN_IF_ERROR(WriteNew(key, pair.private_key, 0600));
  TM_RETURN_IF_ERROR(WriteNew(cert, pair.certificate, 0644));
  written.push_back({cert, what});
  written.push_back({key, what + " (private key)"});
  return Status::Ok();
}

std::chrono::system_clock::time_point DaysFromNow(int days) {
  return std::chrono::system_clock::now() + std::chrono::hours(24 * days);
}

}  // namespace

Result<PemPair> MakeCertificateAuthority(const std::string& name, int valid_days) {
  auto key = NewKey();
  if (!key.ok()) return key.error();
  auto cert = NewCertificate(key->get(), {{"O", name}, {"CN", "Terramesh team CA " + name}},
                             std::chrono::system_clock::now() - std::chrono::minutes(5),
                             DaysFromNow(valid_days));
  if (!cert.ok()) return cert.error();
  X509* x = cert->get();
  if (X509_set_issuer_name(x, X509_get_subject_name(x)) != 1) return OpenSslError("issuer");
  TM_RETURN_IF_ERROR(AddExtension(x, x, NID_basic_constraints, "critical,CA:TRUE,pathlen:0"));
  TM_RETURN_IF_ERROR(AddExtension(x, x, NID_key_usage, "critical,keyCertSign,cRLSign"));
  TM_RETURN_IF_ERROR(AddExtension(x, x, NID_subject_key_identifier, "hash"));
  if (X509_sign(x, key->get(), EVP_sha256()) == 0) return OpenSslError("signing the CA");
  return PemPair{ToPem(x), ToPem(key->get())};
}

Result<PemPair> IssueCertificate(const PemPair& ca, const CertificateSpec& spec) {
  auto ca_cert = ParseCert(ca.certificate);
  if (!ca_cert.ok()) return InvalidArgument("CA certificate: " + ca_cert.error().message);
  auto ca_key = ParseKey(ca.private_key);
  if (!ca_key.ok()) return InvalidArgument("CA key: " + ca_key.error().message);
  auto key = NewKey();
  if (!key.ok()) return key.error();
  std::string org;
  if (X509_NAME* issuer = X509_get_subject_name(ca_cert->get()); issuer != nullptr) {
    char buffer[256] = {};
    if (X509_NAME_get_text_by_NID(issuer, NID_organizationName, buffer, sizeof buffer) > 0) {
      org = buffer;
    }
  }
  auto cert = NewCertificate(
      key->get(),
      {{"O", org.empty() ? "terramesh" : org}, {"OU", spec.role}, {"CN", spec.common_name}},
      spec.not_before, spec.not_after);
  if (!cert.ok()) return cert.error();
  X509* x = cert->get();
  if (X509_set_issuer_name(x, X509_get_subject_name(ca_cert->get())) != 1) {
    return OpenSslError("issuer");
  }
  TM_RETURN_IF_ERROR(AddExtension(x, ca_cert->get(), NID_basic_constraints, "critical,CA:FALSE"));
  TM_RETURN_IF_ERROR(AddExtension(x, ca_cert->get(), NID_key_usage, "critical,digitalSignature"));
  TM_RETURN_IF_ERROR(AddExtension(x, ca_cert->get(), NID_ext_key_usage,
                                  spec.server ? "serverAuth" : "clientAuth"));
  TM_RETURN_IF_ERROR(AddExtension(x, ca_cert->get(), NID_subject_key_identifier, "hash"));
  TM_RETURN_IF_ERROR(AddExtension(x, ca_cert->get(), NID_authority_key_identifier, "keyid:always"));
  std::string san;
  for (const auto& d : spec.dns) san += (san.empty() ? "" : ",") + std::string("DNS:") + d;
  for (const auto& ip : spec.ips) san += (san.empty() ? "" : ",") + std::string("IP:") + ip;
  if (!san.empty()) TM_RETURN_IF_ERROR(AddExtension(x, ca_cert->get(), NID_subject_alt_name, san));
  if (X509_sign(x, ca_key->get(), EVP_sha256()) == 0) return OpenSslError("signing");
  return PemPair{ToPem(x), ToPem(key->get())};
}

Result<std::vector<WrittenFile>> InitCertificates(const CertsInitOptions& o) {
  if (o.dir.empty()) return InvalidArgument("DIR: empty");
  if (o.valid_days < 1 || o.valid_days > 3650) {
    return InvalidArgument("--days: " + std::to_string(o.valid_days) + " (expected 1 to 3650)");
  }
  std::vector<std::pair<std::string, api::Role>> people;
  for (const auto& [names, role] : {std::pair{&o.operators, api::Role::kOperator},
                                    std::pair{&o.observers, api::Role::kObserver},
                                    std::pair{&o.supervisors, api::Role::kSupervisor}}) {
    for (const std::string& n : *names) {
      TM_RETURN_IF_ERROR(CheckName(n, "name"));
      for (const auto& p : people) {
        if (p.first == n) return InvalidArgument("name: '" + n + "' is given twice");
      }
      people.emplace_back(n, role);
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(o.dir, ec);
  if (ec) return FailedPrecondition(o.dir + ": cannot create (" + ec.message() + ")");
  ::chmod(o.dir.c_str(), 0700);
  if (std::filesystem::exists(o.dir + "/ca.pem")) {
    return AlreadyExists(o.dir +
                         "/ca.pem exists: a team's CA is made once (certs issue adds "
                         "people to it)");
  }
  std::vector<WrittenFile> written;
  auto ca = MakeCertificateAuthority(o.team, o.valid_days);
  if (!ca.ok()) return ca.error();
  TM_RETURN_IF_ERROR(WritePair(o.dir, "ca", *ca, "team CA", written));
  CertificateSpec rover;
  rover.common_name = "rover";
  rover.role = "rover";
  rover.server = true;
  rover.dns = {"localhost", "rover"};
  rover.ips = {"127.0.0.1", "::1"};
  for (const std::string& h : o.rover_hosts) {
    in6_addr v6{};
    in_addr v4{};
    const bool ip =
        inet_pton(AF_INET, h.c_str(), &v4) == 1 || inet_pton(AF_INET6, h.c_str(), &v6) == 1;
    (ip ? rover.ips : rover.dns).push_back(h);
  }
  rover.not_after = DaysFromNow(o.valid_days);
  auto rover_pair = IssueCertificate(*ca, rover);
  if (!rover_pair.ok()) return rover_pair.error();
  TM_RETURN_IF_ERROR(WritePair(o.dir, "rover", *rover_pair, "rover (server)", written));
  for (const auto& [name, role] : people) {
    CertificateSpec spec;
    spec.common_name = name;
    spec.role = std::string(api::RoleName(role));
    spec.not_after = DaysFromNow(o.valid_days);
    auto pair = IssueCertificate(*ca, spec);
    if (!pair.ok()) return pair.error();
    TM_RETURN_IF_ERROR(WritePair(o.dir, name, *pair, spec.role + " " + name, written));
  }
  return written;
}

Result<std::vector<WrittenFile>> IssueInto(const std::string& dir, const std::string& name,
                                           api::Role role, int valid_days) {
  TM_RETURN_IF_ERROR(CheckName(name, "name"));
  if (valid_days < 1 || valid_days > 3650) {
    return InvalidArgument("--days: " + std::to_string(valid_days) + " (expected 1 to 3650)");
  }
  auto cert = ReadFile(dir + "/ca.pem");
  if (!cert.ok()) return cert.error();
  auto key = ReadFile(dir + "/ca.key");
  if (!key.ok()) return key.error();
  CertificateSpec spec;
  spec.common_name = name;
  spec.role = std::string(api::RoleName(role));
  spec.not_after = DaysFromNow(valid_days);
  auto pair = IssueCertificate({*cert, *key}, spec);
  if (!pair.ok()) return pair.error();
  std::vector<WrittenFile> written;
  TM_RETURN_IF_ERROR(WritePair(dir, name, *pair, spec.role + " " + name, written));
  return written;
}

Result<TokenIssued> IssueToken(const std::string& name, api::Role role,
                               const std::string& tokens_file, const std::string& token_out) {
  TM_RETURN_IF_ERROR(CheckName(name, "name"));
  unsigned char random[32];
  if (RAND_bytes(random, sizeof random) != 1) return OpenSslError("random token");
  unsigned char encoded[64] = {};
  const int n = EVP_EncodeBlock(encoded, random, sizeof random);
  std::string token(reinterpret_cast<char*>(encoded), static_cast<size_t>(n));
  for (char& c : token) c = c == '+' ? '-' : c == '/' ? '_' : c;  // URL-safe
  while (!token.empty() && token.back() == '=') token.pop_back();
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int md_n = 0;
  EVP_Digest(token.data(), token.size(), md, &md_n, EVP_sha256(), nullptr);
  static const char* kHex = "0123456789abcdef";
  TokenIssued out;
  out.token = token;
  for (unsigned i = 0; i < md_n; ++i) {
    out.sha256.push_back(kHex[md[i] >> 4]);
    out.sha256.push_back(kHex[md[i] & 15]);
  }
  TM_RETURN_IF_ERROR(WriteNew(token_out, token + "\n", 0600));
  const bool existed = std::filesystem::exists(tokens_file);
  if (!existed) TM_RETURN_IF_ERROR(WriteNew(tokens_file, "tokens:\n", 0600));
  std::ofstream append(tokens_file, std::ios::app);
  append << "  - {name: " << name << ", role: " << api::RoleName(role) << ", sha256: " << out.sha256
         << "}\n";
  if (!append) return FailedPrecondition(tokens_file + ": append failed");
  return out;
}

}  // namespace terramesh::ground
