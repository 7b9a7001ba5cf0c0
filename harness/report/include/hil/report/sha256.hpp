// SHA-256 of a byte stream (OpenSSL's EVP): the golden radio hash, campaign fingerprints. Private to the
// harness's sources.
#pragma once

#include <openssl/evp.h>

#include <iomanip>
#include <sstream>
#include <string>

namespace hil::harness {

class Sha256 {
 public:
  Sha256() : context_(EVP_MD_CTX_new()) { EVP_DigestInit_ex(context_, EVP_sha256(), nullptr); }
  ~Sha256() { EVP_MD_CTX_free(context_); }
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const std::string& data) { EVP_DigestUpdate(context_, data.data(), data.size()); }
  std::string hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int size = 0;
    EVP_DigestFinal_ex(context_, digest, &size);
    std::ostringstream s;
    for (unsigned int i = 0; i < size; ++i) s << std::hex << std::setw(2) << std::setfill('0') << int(digest[i]);
    return s.str();
  }

 private:
  EVP_MD_CTX* context_;
};

}  // namespace hil::harness
