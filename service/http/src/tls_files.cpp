#include "tls_files.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <cstdio>
#include <memory>
#include <stdexcept>

#include "fleet/http/view_server.hpp"

namespace fleet::http {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;
using Cert = std::unique_ptr<X509, decltype(&X509_free)>;
using Key = std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)>;

// No passphrase is asked for: an encrypted key fails to load instead of prompting.
int no_passphrase(char*, int, int, void*) { return -1; }

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

File open(const std::string& path, const char* what) {
  File f(std::fopen(path.c_str(), "r"));
  if (!f) throw std::runtime_error(std::string(what) + " " + path + ": cannot be read");
  return f;
}

}  // namespace

void check_tls_files(const std::string& cert_file, const std::string& key_file) {
  if (cert_file.empty() != key_file.empty())
    throw std::runtime_error("HTTPS needs both --http-cert and --http-key (" +
                             std::string(cert_file.empty() ? "--http-cert" : "--http-key") + " is missing)");
  if (cert_file.empty()) return;
  Cert cert(nullptr, X509_free);
  {
    File f = open(cert_file, "--http-cert");
    cert.reset(PEM_read_X509(f.get(), nullptr, no_passphrase, nullptr));
  }
  if (!cert) throw std::runtime_error("--http-cert " + cert_file + ": not a PEM certificate (" + openssl_error() + ")");
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0)
    throw std::runtime_error("--http-cert " + cert_file + ": the certificate has expired");
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) > 0)
    throw std::runtime_error("--http-cert " + cert_file + ": the certificate is not valid yet");
  Key key(nullptr, EVP_PKEY_free);
  {
    File f = open(key_file, "--http-key");
    key.reset(PEM_read_PrivateKey(f.get(), nullptr, no_passphrase, nullptr));
  }
  if (!key) {
    ERR_clear_error();
    throw std::runtime_error("--http-key " + key_file +
                             ": not an unencrypted PEM private key (the daemon takes no passphrase)");
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    throw std::runtime_error("--http-key " + key_file + " is not the key of the certificate in " + cert_file);
  }
}

bool setup_tls_server(SSL_CTX& ctx, const std::string& cert_file, const std::string& key_file, std::string& error) {
  SSL_CTX_set_options(&ctx, SSL_OP_NO_COMPRESSION | SSL_OP_NO_SESSION_RESUMPTION_ON_RENEGOTIATION);
  SSL_CTX_set_min_proto_version(&ctx, TLS1_2_VERSION);
  SSL_CTX_set_default_passwd_cb(&ctx, no_passphrase);
  if (SSL_CTX_use_certificate_chain_file(&ctx, cert_file.c_str()) != 1) {
    error = "--http-cert " + cert_file + ": " + openssl_error();
    return false;
  }
  if (SSL_CTX_use_PrivateKey_file(&ctx, key_file.c_str(), SSL_FILETYPE_PEM) != 1 || SSL_CTX_check_private_key(&ctx) != 1) {
    error = "--http-key " + key_file + ": " + openssl_error();
    return false;
  }
  return true;
}

}  // namespace fleet::http
