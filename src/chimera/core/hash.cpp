// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/hash.hpp"

#include <openssl/evp.h>

#include <fstream>
#include <memory>

namespace chimera {

namespace {
struct Digest {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx{EVP_MD_CTX_new(), &EVP_MD_CTX_free};
  Digest() { EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr); }
  void update(const char* p, size_t n) { EVP_DigestUpdate(ctx.get(), p, n); }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    EVP_DigestFinal_ex(ctx.get(), md, &len);
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (unsigned i = 0; i < len; ++i) {
      out += digits[md[i] >> 4];
      out += digits[md[i] & 15];
    }
    return out;
  }
};
}  // namespace

std::string sha256_hex(const std::string& bytes) {
  Digest d;
  d.update(bytes.data(), bytes.size());
  return d.hex();
}

Result<std::string> sha256_files(const std::vector<std::filesystem::path>& files) {
  Digest d;
  std::vector<char> buf(1 << 16);
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) return bad_input(f.string(), "cannot open file");
    while (in) {
      in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
      d.update(buf.data(), static_cast<size_t>(in.gcount()));
    }
  }
  return d.hex();
}

}  // namespace chimera
