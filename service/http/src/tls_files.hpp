#pragma once
// The web view's TLS setup, kept out of the public header (it names OpenSSL's types).
#include <openssl/ssl.h>

#include <string>

namespace fleet::http {

/// Sets `ctx` up to serve: TLS 1.2 or later, no compression, the certificate chain and
/// its key. False, with `error` saying what OpenSSL refused, when it cannot.
bool setup_tls_server(SSL_CTX& ctx, const std::string& cert_file, const std::string& key_file, std::string& error);

}  // namespace fleet::http
