#include "common/security/keystore.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <stdexcept>

namespace shoal::security {
namespace {

namespace fs = std::filesystem;

template <auto Free>
struct Deleter {
  template <class T>
  void operator()(T* p) const {
    Free(p);
  }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7_free>>;

[[noreturn]] void Fail(const std::string& file, const std::string& why) {
  ERR_clear_error();
  throw std::runtime_error(file + ": " + why);
}

std::string OpenSslReason() {
  const unsigned long e = ERR_peek_last_error();
  if (e == 0) return "";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(" (") + buf + ")";
}

Bio OpenFile(const std::string& file) {
  if (!fs::is_regular_file(file)) Fail(file, "no such file");
  Bio b(BIO_new_file(file.c_str(), "r"));
  if (!b) Fail(file, "cannot read it");
  return b;
}

Cert ReadCert(const std::string& file) {
  Bio b = OpenFile(file);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) Fail(file, "not a PEM certificate" + OpenSslReason());
  return c;
}

std::string Subject(X509* cert) {
  Bio mem(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(mem.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

Store StoreOf(const std::string& ca_file) {
  Cert ca = ReadCert(ca_file);
  Store store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) Fail(ca_file, "cannot use it as a CA" + OpenSslReason());
  return store;
}

// The text between <tag> and </tag>, trimmed; empty if absent.
std::string Element(const std::string& xml, const std::string& tag, size_t from = 0) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const size_t a = xml.find(open, from);
  if (a == std::string::npos) return "";
  const size_t b = xml.find(close, a);
  if (b == std::string::npos) return "";
  std::string s = xml.substr(a + open.size(), b - a - open.size());
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

std::string LocalText(std::time_t t) {
  tm local{};
  localtime_r(&t, &local);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &local);
  return buf;
}

}  // namespace

std::time_t ParseLocalTime(const std::string& text) {
  std::string s = text;
  if (!s.empty() && (s.back() == 'Z' || s.back() == 'z')) s.pop_back();
  tm t{};
  const char* end = strptime(s.c_str(), "%Y-%m-%dT%H:%M:%S", &t);
  if (end == nullptr || *end != '\0')
    throw std::invalid_argument("'" + text + "': expected a time like 2027-01-31T12:00:00");
  t.tm_isdst = -1;
  return std::mktime(&t);
}

std::string VerifiedContent(const std::string& file, const std::string& ca_file) {
  Store store = StoreOf(ca_file);
  Bio in = OpenFile(file);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) Fail(file, "not an S/MIME signed document" + OpenSslReason());
  Bio out(BIO_new(BIO_s_mem()));
  // PKCS7_TEXT: the signed part starts with a text/plain MIME header, which
  // is how Fast DDS wants it signed (openssl smime -sign -text).
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    Fail(file, "its signature does not verify against " + ca_file +
                   " (tampered with, or signed by another CA)" + OpenSslReason());
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

std::vector<std::string> EnclaveNames(const std::string& keystore) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(keystore) / "enclaves", ec))
    if (e.is_directory()) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

const std::string& CheckKeystoreFolder(const std::string& keystore, const std::string& where) {
  if (!fs::is_directory(keystore))
    throw std::invalid_argument(where + ": security: no such keystore folder " + keystore + " (tools/make-certs makes one)");
  return keystore;
}

Enclave LoadEnclave(const std::string& keystore, const std::string& name, std::time_t now) {
  if (!fs::is_directory(keystore)) Fail("--security " + keystore, "no such keystore (tools/make-certs makes one)");
  Enclave e;
  e.keystore = fs::absolute(keystore).lexically_normal().string();
  e.name = name;
  const fs::path root(e.keystore), dir = root / "enclaves" / name;
  if (!fs::is_directory(dir)) {
    std::string have;
    const auto names = EnclaveNames(e.keystore);
    for (size_t i = 0; i < names.size() && i < 12; ++i) have += (i ? ", " : "") + names[i];
    if (names.size() > 12) have += ", … (" + std::to_string(names.size()) + " in all)";
    Fail(dir.string(), "no enclave '" + name + "' in the keystore (it has " + (have.empty() ? "none" : have) +
                           "; tools/make-certs adds one, --enclave picks another)");
  }
  e.identity_ca = (root / "identity_ca.cert.pem").string();
  e.permissions_ca = (root / "permissions_ca.cert.pem").string();
  e.governance = (root / "governance.p7s").string();
  e.identity_certificate = (dir / "cert.pem").string();
  e.private_key = (dir / "key.pem").string();
  e.permissions = (dir / "permissions.p7s").string();

  // The identity: issued by the identity CA, in its validity, with its key.
  Cert cert = ReadCert(e.identity_certificate);
  {
    Store store = StoreOf(e.identity_ca);
    StoreCtx ctx(X509_STORE_CTX_new());
    if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1)
      Fail(e.identity_certificate, "cannot check it" + OpenSslReason());
    X509_STORE_CTX_set_time(ctx.get(), 0, now);
    if (X509_verify_cert(ctx.get()) != 1)
      Fail(e.identity_certificate, std::string("not a valid identity from ") + e.identity_ca + " (" +
                                       X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
  }
  {
    Bio b = OpenFile(e.private_key);
    Key key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
    if (!key) Fail(e.private_key, "not a PEM private key" + OpenSslReason());
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      Fail(e.private_key, "is not the key of " + e.identity_certificate);
  }
  e.subject = Subject(cert.get());

  VerifiedContent(e.governance, e.permissions_ca);
  const std::string permissions = VerifiedContent(e.permissions, e.permissions_ca);
  // The grant for this identity: Fast DDS looks it up by subject, exactly.
  std::string not_before, not_after;
  bool found = false;
  for (size_t at = 0; !found && (at = permissions.find("<grant", at)) != std::string::npos; ++at) {
    // Each grant on its own: a field missing from one must not be read from the next.
    const size_t end = permissions.find("</grant>", at);
    const std::string grant = permissions.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (Element(grant, "subject_name") != e.subject) continue;
    not_before = Element(grant, "not_before");
    not_after = Element(grant, "not_after");
    found = true;
  }
  if (!found)
    Fail(e.permissions, "no grant for " + e.subject + " (the subject of " + e.identity_certificate + ")");
  std::time_t from = 0;
  try {
    from = ParseLocalTime(not_before);
    e.not_after = ParseLocalTime(not_after);
  } catch (const std::invalid_argument& x) {
    Fail(e.permissions, std::string("the grant's validity ") + x.what());
  }
  if (now < from)
    Fail(e.permissions, "the grant for " + e.subject + " is not valid before " + not_before + " (local time; now " +
                            LocalText(now) + ")");
  if (now > e.not_after)
    Fail(e.permissions, "the grant for " + e.subject + " expired at " + not_after + " (local time; now " +
                            LocalText(now) + "): sign a new one (tools/make-certs)");
  return e;
}

}  // namespace shoal::security
