// Writes the record log fuzzer's seeds: valid logs of 0, 1 and 50 records, written by the real
// writer so that the seeds follow the format wherever it goes. The fuzzer starts from a log the
// reader accepts, which random bytes almost never are (a CRC must match).
//
//   record_log_seeds DIR
#include <cstdio>
#include <filesystem>
#include <string>

#include "sabodem/server/store/record_log.h"

namespace {

bool write_log(const std::string& path, int records) {
  std::filesystem::remove(path);  // open() appends to what is there
  sabodem::server::RecordLog log;
  if (sabodem::Status s = log.open(path, /*writable=*/true); !s) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), s.error().to_string().c_str());
    return false;
  }
  for (int i = 0; i < records; ++i) {
    // one empty payload (a legal record that is easy to mistake for padding), and lengths past
    // 255 so that a length's second byte is not always 0
    const std::size_t len = i == 1 ? 0 : static_cast<std::size_t>((i * 37 + 5) % 300);
    std::string payload(len, '\0');
    for (std::size_t k = 0; k < len; ++k) payload[k] = static_cast<char>((i * 31 + k * 7) & 0xFF);
    if (sabodem::Status s = log.append(payload); !s) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), s.error().to_string().c_str());
      return false;
    }
  }
  if (sabodem::Status s = log.sync(); !s) return false;
  log.close();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  bool ok = true;
  for (int n : {0, 1, 50})
    ok = write_log((dir / ("records-" + std::to_string(n) + ".log")).string(), n) && ok;
  return ok ? 0 : 1;
}
