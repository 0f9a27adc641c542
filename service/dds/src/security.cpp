#include "fleet/dds/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <memory>
#include <regex>
#include <stdexcept>

namespace fleet::dds {

namespace {

namespace fs = std::filesystem;

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  ERR_clear_error();
  throw std::runtime_error("DDS Security: " + file + ": " + what);
}

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  if (!e) return "unknown error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

Bio open_file(const std::string& path) {
  if (!fs::exists(path)) fail(path, "missing (make it with deploy/security/make-fleet-pki.sh)");
  Bio b(BIO_new_file(path.c_str(), "r"));
  if (!b) fail(path, "cannot be read");
  return b;
}

Cert read_cert(const std::string& path) {
  Bio b = open_file(path);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) fail(path, "not a PEM certificate (" + openssl_error() + ")");
  return c;
}

Store store_of(const std::string& ca_path) {
  Store s(X509_STORE_new());
  Cert ca = read_cert(ca_path);
  X509_STORE_add_cert(s.get(), ca.get());
  return s;
}

std::string asn1_text(const ASN1_TIME* t) {
  Bio b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string subject_of(X509* c) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(c), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

/// The certificate chains to the CA, and is valid now.
void verify_cert(X509* cert, const std::string& path, const std::string& ca_path) {
  Store store = store_of(ca_path);
  StoreCtx ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) == 1) return;
  const int err = X509_STORE_CTX_get_error(ctx.get());
  if (err == X509_V_ERR_CERT_HAS_EXPIRED)
    fail(path, "certificate expired on " + asn1_text(X509_get0_notAfter(cert)) + " (renew it: make-fleet-pki.sh --renew)");
  if (err == X509_V_ERR_CERT_NOT_YET_VALID)
    fail(path, "certificate not valid before " + asn1_text(X509_get0_notBefore(cert)));
  fail(path, std::string("certificate not accepted by the fleet's identity CA ") + ca_path + ": " +
                 X509_verify_cert_error_string(err));
}

/// The S/MIME document's content, verified against the permissions CA.
std::string verified_content(const std::string& path, const std::string& ca_path) {
  Bio in = open_file(path);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) fail(path, "not a signed S/MIME document (" + openssl_error() + ")");
  Store store = store_of(ca_path);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    fail(path, "signature not made by the fleet's permissions CA " + ca_path + " (" + openssl_error() + ")");
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string element(const std::string& xml, const std::string& tag) {
  std::smatch m;
  if (!std::regex_search(xml, m, std::regex("<" + tag + ">\\s*([^<]*?)\\s*</" + tag + ">"))) return {};
  return m[1];
}

/// "2026-12-16T14:00:00" (UTC) as seconds since the epoch, or -1.
std::time_t parse_utc(const std::string& s) {
  std::tm tm{};
  if (!strptime(s.c_str(), "%Y-%m-%dT%H:%M:%S", &tm)) return -1;
  return timegm(&tm);
}

std::string without_spaces(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), ' '), s.end());
  return s;
}

void check_permissions(const std::string& path, const std::string& ca_path, const std::string& subject) {
  const std::string xml = verified_content(path, ca_path);
  const std::string granted = element(xml, "subject_name");
  if (without_spaces(granted) != without_spaces(subject))
    fail(path, "grants '" + granted + "', but the certificate is '" + subject + "'");
  const std::time_t now = std::time(nullptr);
  const std::string nb = element(xml, "not_before"), na = element(xml, "not_after");
  const std::time_t from = parse_utc(nb), to = parse_utc(na);
  if (from < 0 || to < 0) fail(path, "validity dates missing or malformed");
  if (now > to) fail(path, "permissions expired on " + na + " UTC (re-issue them: make-fleet-pki.sh --renew)");
  if (now < from) fail(path, "permissions not valid before " + nb + " UTC");
}

std::string file_url(const std::string& path) { return "file://" + fs::absolute(path).lexically_normal().string(); }

struct Paths {
  std::string identity_ca, permissions_ca, governance, cert, key, permissions;
};

Paths paths_of(const Security& s) {
  const std::string own = s.dir + "/identities/" + s.identity;
  return {s.dir + "/identity_ca.pem", s.dir + "/permissions_ca.pem", s.dir + "/governance.p7s",
          own + "/cert.pem",          own + "/key.pem",              own + "/permissions.p7s"};
}

}  // namespace

std::string agent_partition(const std::string& id) { return "agent/" + id; }

bool securable_id(const std::string& id) {
  static const std::regex ok("[A-Za-z0-9_.-]{1,64}");
  return std::regex_match(id, ok);
}

void check_credentials(const Security& s) {
  if (!s.enabled()) return;
  if (!fs::is_directory(s.dir)) fail(s.dir, "not a directory of fleet credentials (make-fleet-pki.sh OUT)");
  for (const std::string& id : s.agents)
    if (!securable_id(id))
      throw std::runtime_error("DDS Security: agent id '" + id +
                               "' cannot be secured: use 1-64 characters of A-Z a-z 0-9 _ . -");
  const Paths p = paths_of(s);
  if (!fs::is_directory(s.dir + "/identities/" + s.identity))
    fail(s.dir + "/identities/" + s.identity, "no such identity (issue it: make-fleet-pki.sh " + s.dir + " ...)");
  Cert cert = read_cert(p.cert);
  verify_cert(cert.get(), p.cert, p.identity_ca);
  {
    Bio b = open_file(p.key);
    Key key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
    if (!key) fail(p.key, "not a PEM private key (" + openssl_error() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) fail(p.key, "does not belong to " + p.cert);
  }
  (void)verified_content(p.governance, p.permissions_ca);
  check_permissions(p.permissions, p.permissions_ca, subject_of(cert.get()));
}

void apply_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const Security& s) {
  if (!s.enabled()) return;
  const Paths p = paths_of(s);
  auto& props = qos.properties().properties();
  auto set = [&](const std::string& name, const std::string& value) { props.emplace_back(name, value); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", file_url(p.identity_ca));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", file_url(p.cert));
  set("dds.sec.auth.builtin.PKI-DH.private_key", file_url(p.key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", file_url(p.permissions_ca));
  set("dds.sec.access.builtin.Access-Permissions.governance", file_url(p.governance));
  set("dds.sec.access.builtin.Access-Permissions.permissions", file_url(p.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace fleet::dds
