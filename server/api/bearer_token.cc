#include "sabodem/server/api/bearer_token.h"

#include <algorithm>

namespace sabodem::server {

bool bearer_matches(const std::string& authorization, const std::string& token) {
  const std::string want = "Bearer " + token;
  unsigned char diff = authorization.size() == want.size() ? 0 : 1;
  const std::size_t n = std::max(authorization.size(), want.size());
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x =
        i < authorization.size() ? static_cast<unsigned char>(authorization[i]) : 0;
    const unsigned char y = i < want.size() ? static_cast<unsigned char>(want[i]) : 0;
    diff |= x ^ y;
  }
  return diff == 0;
}

}  // namespace sabodem::server
