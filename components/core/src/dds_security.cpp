#include "gust/core/dds_security.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <memory>

namespace gust {

namespace {

template <class T, void (*Free)(T*)>
struct OpenSslDeleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, OpenSslDeleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, OpenSslDeleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, OpenSslDeleter<X509_STORE, X509_STORE_free>>;
using StoreContext = std::unique_ptr<X509_STORE_CTX, OpenSslDeleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Key = std::unique_ptr<EVP_PKEY, OpenSslDeleter<EVP_PKEY, EVP_PKEY_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, OpenSslDeleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::string& file, const std::string& problem) {
  ERR_clear_error();
  throw SecurityError("DDS-Security keystore file " + file + ": " + problem);
}

void check_readable(const std::string& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) fail(file, "does not exist (scripts/security writes it)");
  if (!S_ISREG(st.st_mode)) fail(file, "is not a regular file");
  if (::access(file.c_str(), R_OK) != 0) fail(file, "is not readable by this user");
}

Bio open_file(const std::string& file) {
  check_readable(file);
  Bio bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) fail(file, "cannot be opened");
  return bio;
}

X509Ptr read_certificate(const std::string& file) {
  Bio bio = open_file(file);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(file, "is not a PEM X.509 certificate");
  return cert;
}

std::string asn1_time(const ASN1_TIME* t) {
  Bio bio(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(bio.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

// A signed document's S/MIME signature verifies against the CA (as Fast DDS checks it).
void check_signed(const std::string& file, X509_STORE* store) {
  Bio bio = open_file(file);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(bio.get(), &content));
  Bio content_owner(content);
  if (!p7) fail(file, "is not an S/MIME signed document (openssl smime -sign, as scripts/security writes it)");
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store, content, out.get(), PKCS7_TEXT) != 1)
    fail(file, "its signature does not verify against the CA (the document was changed after it was signed, "
               "or another CA signed it)");
}

}  // namespace

KeystoreFiles keystore_files(const std::string& dir, const std::string& identity) {
  const std::filesystem::path d(dir);
  return {(d / "ca.pem").string(), (d / "governance.p7s").string(), (d / identity / "cert.pem").string(),
          (d / identity / "key.pem").string(), (d / identity / "permissions.p7s").string()};
}

void check_keystore(const std::string& dir, const std::string& identity) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw SecurityError("DDS-Security keystore " + dir + ": is not a directory (scripts/security DIR writes one)");
  if (identity.empty() || identity.find('/') != std::string::npos)
    throw SecurityError("DDS-Security identity '" + identity + "': must be a folder name in " + dir);
  const std::string id_dir = (std::filesystem::path(dir) / identity).string();
  if (::stat(id_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw SecurityError("DDS-Security identity '" + identity + "': no folder " + id_dir +
                        " (scripts/security DIR writes one per process)");
  const KeystoreFiles f = keystore_files(dir, identity);

  X509Ptr ca = read_certificate(f.ca);
  Store store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) fail(f.ca, "cannot be used as a CA");

  X509Ptr cert = read_certificate(f.certificate);
  StoreContext ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1)
    fail(f.certificate, "cannot be verified (out of memory)");
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    if (err == X509_V_ERR_CERT_HAS_EXPIRED)
      fail(f.certificate, "expired on " + asn1_time(X509_get0_notAfter(cert.get())) +
                              " (reissue it: scripts/security " + dir + ")");
    if (err == X509_V_ERR_CERT_NOT_YET_VALID)
      fail(f.certificate, "not valid before " + asn1_time(X509_get0_notBefore(cert.get())) + " (check the clock)");
    fail(f.certificate, std::string("is not a valid certificate of the CA ") + f.ca + ": " +
                            X509_verify_cert_error_string(err));
  }

  {
    Bio bio = open_file(f.private_key);
    Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!key) fail(f.private_key, "is not an unencrypted PEM private key");
    if (X509_check_private_key(cert.get(), key.get()) != 1) fail(f.private_key, "is not the key of " + f.certificate);
  }

  check_signed(f.governance, store.get());
  check_signed(f.permissions, store.get());
}

}  // namespace gust
