#include "rover_server/auth.hpp"

#include <arpa/inet.h>
#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <unordered_map>
#include <vector>

#include <grpc/grpc_security_constants.h>
#include <grpcpp/security/tls_certificate_provider.h>
#include <grpcpp/security/tls_credentials_options.h>
#include <yaml-cpp/yaml.h>

#include "common/core/text.hpp"

namespace terramesh::rover {
namespace {

struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct StoreFree {
  void operator()(X509_STORE* s) const { X509_STORE_free(s); }
};
struct CtxFree {
  void operator()(X509_STORE_CTX* c) const { X509_STORE_CTX_free(c); }
};
struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
using X509Ptr = std::unique_ptr<X509, X509Free>;

// Every certificate in a PEM text, in order.
std::vector<X509Ptr> ReadCertificates(std::string_view pem) {
  std::vector<X509Ptr> out;
  std::unique_ptr<BIO, BioFree> bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  if (!bio) return out;
  while (X509* x = PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr)) out.emplace_back(x);
  return out;
}

std::string NameEntry(X509_NAME* name, int nid) {
  const int index = X509_NAME_get_index_by_NID(name, nid, -1);
  if (index < 0) return "";
  ASN1_STRING* data = X509_NAME_ENTRY_get_data(X509_NAME_get_entry(name, index));
  unsigned char* utf8 = nullptr;
  const int n = ASN1_STRING_to_UTF8(&utf8, data);
  if (n < 0) return "";
  std::string out(reinterpret_cast<char*>(utf8), static_cast<size_t>(n));
  OPENSSL_free(utf8);
  return out;
}

int64_t MTimeNs(const std::string& path) {
  struct stat st {};
  if (path.empty() || stat(path.c_str(), &st) != 0) return -1;
  return static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

Result<std::string> ReadText(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(std::string(what) + ": cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct TokenEntry {
  std::string name;
  api::Role role = api::Role::kObserver;
};

Result<std::unordered_map<std::string, TokenEntry>> LoadTokens(const std::string& path) {
  auto text = ReadText(path, "tokens_file");
  if (!text.ok()) return text.error();
  std::unordered_map<std::string, TokenEntry> out;
  try {
    const YAML::Node root = YAML::Load(*text);
    const YAML::Node list = root["tokens"];
    if (!root.IsMap() || !list || !list.IsSequence()) {
      return InvalidArgument(path + ": expected 'tokens:' with a list of {name, role, sha256}");
    }
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string at = path + ": tokens[" + std::to_string(i) + "]";
      const YAML::Node t = list[i];
      if (!t.IsMap() || !t["name"] || !t["role"] || !t["sha256"]) {
        return InvalidArgument(at + ": expected name, role and sha256");
      }
      TokenEntry e;
      e.name = t["name"].as<std::string>();
      TM_RETURN_IF_ERROR(CheckText(at + ".name", e.name, kNameLimit));
      auto role = api::ParseRole(t["role"].as<std::string>());
      if (!role.ok()) return InvalidArgument(at + ".role: " + role.error().message);
      e.role = *role;
      std::string hash = t["sha256"].as<std::string>();
      if (hash.size() != 64 || hash.find_first_not_of("0123456789abcdef") != std::string::npos) {
        return InvalidArgument(at + ".sha256: expected 64 lower-case hex digits");
      }
      if (!out.emplace(hash, e).second) return InvalidArgument(at + ": a duplicate token");
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgument(path + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return out;
}

// A file's contents, read again when its modification time changes (checked at most every
// interval).
template <class T>
class Reloaded {
 public:
  using Loader = std::function<Result<T>(const std::string&)>;
  Reloaded(std::string path, double interval_s, Loader load)
      : path_(std::move(path)), interval_(interval_s), load_(std::move(load)) {}

  Status Load() {
    auto v = load_(path_);
    if (!v.ok()) return v.error();
    value_ = std::make_shared<const T>(std::move(v).value());
    mtime_ = MTimeNs(path_);
    ++generation_;
    return Status::Ok();
  }

  // The current value and its generation; a changed file that fails to load keeps the last good
  // value (and says so once on stderr).
  std::pair<std::shared_ptr<const T>, uint64_t> Get() {
    std::lock_guard lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (now - checked_ >= interval_) {
      checked_ = now;
      if (const int64_t m = MTimeNs(path_); m != mtime_) {
        auto v = load_(path_);
        if (v.ok()) {
          value_ = std::make_shared<const T>(std::move(v).value());
          ++generation_;
        } else {
          std::fprintf(stderr, "rover_server: keeping the previous %s: %s\n", path_.c_str(),
                       v.error().message.c_str());
        }
        mtime_ = m;
      }
    }
    return {value_, generation_};
  }

 private:
  const std::string path_;
  const std::chrono::duration<double> interval_;
  const Loader load_;
  std::mutex mutex_;
  std::shared_ptr<const T> value_;
  int64_t mtime_ = -1;
  uint64_t generation_ = 0;
  std::chrono::steady_clock::time_point checked_ = std::chrono::steady_clock::now();
};

struct TrustStore {
  std::shared_ptr<X509_STORE> store;
};

Result<TrustStore> LoadTrustStore(const std::string& path) {
  auto pem = ReadText(path, "tls CA");
  if (!pem.ok()) return pem.error();
  auto certs = ReadCertificates(*pem);
  if (certs.empty()) return InvalidArgument("tls CA: " + path + " holds no PEM certificate");
  std::shared_ptr<X509_STORE> store(X509_STORE_new(), StoreFree{});
  for (auto& c : certs) {
    if (X509_STORE_add_cert(store.get(), c.get()) != 1) {
      return InvalidArgument("tls CA: " + path + ": a certificate could not be added");
    }
  }
  return TrustStore{std::move(store)};
}

struct CachedIdentity {
  Result<api::Principal> principal = Unauthenticated("");
  time_t not_after = 0;
  uint64_t generation = 0;
};

}  // namespace

std::string Sha256Hex(std::string_view bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(bytes.data(), bytes.size(), md, &n, EVP_sha256(), nullptr);
  static const char* kHex = "0123456789abcdef";
  std::string out;
  out.reserve(2 * n);
  for (unsigned i = 0; i < n; ++i) {
    out.push_back(kHex[md[i] >> 4]);
    out.push_back(kHex[md[i] & 15]);
  }
  return out;
}

struct Authenticator::Impl {
  AuthConfig config;
  std::shared_ptr<grpc::ServerCredentials> credentials;
  std::unique_ptr<Reloaded<TrustStore>> trust;
  std::unique_ptr<Reloaded<std::unordered_map<std::string, TokenEntry>>> tokens;
  std::mutex cache_mutex;
  std::unordered_map<std::string, CachedIdentity> cache;  // by the leaf's SHA-256

  Result<api::Principal> FromCertificate(std::string_view leaf_pem, std::string_view chain_pem);
  Result<api::Principal> Verify(std::string_view leaf_pem, std::string_view chain_pem,
                                X509_STORE* store, time_t* not_after);
  Result<api::Principal> FromToken(std::string_view token);
};

Result<api::Principal> Authenticator::Impl::Verify(std::string_view leaf_pem,
                                                   std::string_view chain_pem, X509_STORE* store,
                                                   time_t* not_after) {
  auto leaf = ReadCertificates(leaf_pem);
  if (leaf.empty()) return Unauthenticated("client certificate: not a PEM certificate");
  X509* cert = leaf.front().get();
  const std::string cn = NameEntry(X509_get_subject_name(cert), NID_commonName);
  const std::string who = "certificate CN=" + EscapeControl(cn.substr(0, kQuoteBytes));
  // Intermediates the client sent (the leaf is the chain's first entry).
  auto chain = ReadCertificates(chain_pem);
  STACK_OF(X509)* untrusted = sk_X509_new_null();
  for (size_t i = 1; i < chain.size(); ++i) sk_X509_push(untrusted, chain[i].get());
  std::unique_ptr<X509_STORE_CTX, CtxFree> ctx(X509_STORE_CTX_new());
  int verified = 0, error = X509_V_ERR_UNSPECIFIED;
  if (ctx && X509_STORE_CTX_init(ctx.get(), store, cert, untrusted) == 1) {
    X509_STORE_CTX_set_purpose(ctx.get(), X509_PURPOSE_SSL_CLIENT);
    verified = X509_verify_cert(ctx.get());
    error = X509_STORE_CTX_get_error(ctx.get());
  }
  sk_X509_free(untrusted);
  if (verified != 1) return Unauthenticated(who + ": " + X509_verify_cert_error_string(error));
  // The validity end, for the cache (ASN1_TIME to time_t).
  struct tm end {};
  if (ASN1_TIME_to_tm(X509_get0_notAfter(cert), &end) == 1) *not_after = timegm(&end);
  api::Principal p;
  p.method = api::AuthMethod::kCertificate;
  p.name = cn;
  if (Status s = CheckText("certificate CN", cn, kNameLimit); !s.ok()) {
    return Unauthenticated(s.error().message);
  }
  const std::string ou = NameEntry(X509_get_subject_name(cert), NID_organizationalUnitName);
  auto role = api::ParseRole(ou);
  if (!role.ok()) {
    return Unauthenticated(who + ": the subject's OU " + Quote(ou) +
                           " is not a role (observer, operator or supervisor)");
  }
  p.role = *role;
  return p;
}

Result<api::Principal> Authenticator::Impl::FromCertificate(std::string_view leaf_pem,
                                                            std::string_view chain_pem) {
  auto [store, generation] = trust->Get();
  const std::string key = Sha256Hex(leaf_pem);
  const time_t now = std::time(nullptr);
  {
    std::lock_guard lock(cache_mutex);
    if (auto it = cache.find(key); it != cache.end() && it->second.generation == generation &&
                                   (!it->second.principal.ok() || now < it->second.not_after)) {
      return it->second.principal;
    }
  }
  CachedIdentity entry;
  entry.generation = generation;
  entry.principal = Verify(leaf_pem, chain_pem, store->store.get(), &entry.not_after);
  std::lock_guard lock(cache_mutex);
  if (cache.size() >= 4096) cache.clear();  // bounded: the team's certificates fit many times
  cache[key] = entry;
  return entry.principal;
}

Result<api::Principal> Authenticator::Impl::FromToken(std::string_view token) {
  if (!tokens) return Unauthenticated("bearer token: this rover has no token file");
  auto [table, generation] = tokens->Get();
  (void)generation;
  auto it = table->find(Sha256Hex(token));
  if (it == table->end()) return Unauthenticated("bearer token: not in the rover's token file");
  api::Principal p;
  p.name = it->second.name;
  p.role = it->second.role;
  p.method = api::AuthMethod::kToken;
  return p;
}

Authenticator::Authenticator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Authenticator::~Authenticator() = default;

Result<std::unique_ptr<Authenticator>> Authenticator::Create(const AuthConfig& config) {
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  const unsigned refresh =
      static_cast<unsigned>(std::max(1.0, std::ceil(config.reload_interval_s)));
  if (config.tls()) {
    impl->trust = std::make_unique<Reloaded<TrustStore>>(config.ca_file(), config.reload_interval_s,
                                                         LoadTrustStore);
    TM_RETURN_IF_ERROR(impl->trust->Load());
    // The rover's own key and certificate (and the CA sent to clients) are watched by gRPC's
    // file watcher: a renewed certificate is served without a restart. Client certificates are
    // requested but verified here, per call, so a refusal names its reason and is audited.
    auto provider = std::make_shared<grpc::experimental::FileWatcherCertificateProvider>(
        config.key_file(), config.cert_file(), config.ca_file(), refresh);
    grpc::experimental::TlsServerCredentialsOptions options(provider);
    options.watch_identity_key_cert_pairs();
    options.watch_root_certs();
    options.set_cert_request_type(GRPC_SSL_REQUEST_CLIENT_CERTIFICATE_BUT_DONT_VERIFY);
    impl->credentials = grpc::experimental::TlsServerCredentials(options);
    if (!impl->credentials) return InvalidArgument("tls: gRPC refused the TLS credentials");
  } else {
    impl->credentials = grpc::InsecureServerCredentials();
  }
  if (!config.tokens_file.empty()) {
    impl->tokens = std::make_unique<Reloaded<std::unordered_map<std::string, TokenEntry>>>(
        config.tokens_file, config.reload_interval_s, LoadTokens);
    TM_RETURN_IF_ERROR(impl->tokens->Load());
  }
  return std::unique_ptr<Authenticator>(new Authenticator(std::move(impl)));
}

std::shared_ptr<grpc::ServerCredentials> Authenticator::ServerCredentials() const {
  return impl_->credentials;
}

bool Authenticator::secure() const { return impl_->config.tls(); }

Result<api::Principal> Authenticator::Authenticate(const grpc::ServerContext& context) {
  // A bearer token, when given, decides (and must be valid).
  const auto& metadata = context.client_metadata();
  if (auto it = metadata.find("authorization"); it != metadata.end()) {
    const std::string_view value(it->second.data(), it->second.size());
    constexpr std::string_view kBearer = "Bearer ";
    if (value.substr(0, kBearer.size()) != kBearer) {
      return Unauthenticated("authorization: expected 'Bearer TOKEN'");
    }
    return impl_->FromToken(value.substr(kBearer.size()));
  }
  if (!impl_->config.tls()) {
    api::Principal p;
    p.name = impl_->config.insecure_name;
    p.role = impl_->config.insecure_role;
    p.method = api::AuthMethod::kInsecure;
    return p;
  }
  const auto auth = context.auth_context();
  if (auth) {
    auto leaf = auth->FindPropertyValues(GRPC_X509_PEM_CERT_PROPERTY_NAME);
    if (!leaf.empty()) {
      auto chain = auth->FindPropertyValues(GRPC_X509_PEM_CERT_CHAIN_PROPERTY_NAME);
      return impl_->FromCertificate(
          std::string_view(leaf.front().data(), leaf.front().size()),
          chain.empty() ? std::string_view()
                        : std::string_view(chain.front().data(), chain.front().size()));
    }
  }
  return Unauthenticated(
      "no client certificate and no bearer token: this rover serves mTLS (docs/api.md, "
      "\"Trust model\")");
}

}  // namespace terramesh::rover
