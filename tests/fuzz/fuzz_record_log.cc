// libFuzzer target: the record log reader given any file. A log on disk may be torn by a crash,
// damaged by the disk or not a log at all, and the server opens whatever it finds when it starts
// (server/store/job_store.cc), so the reader must index it without a crash or a sanitizer report,
// and read back exactly the records it counted.
//
// Only open / size / read / close are used, and nothing is assumed of how the reader handles a
// damaged record (skip, stop, or an error from open): only what the header promises.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sabodem/server/store/record_log.h"

namespace {

// One file per process, so that libFuzzer's -jobs / -fork workers do not overwrite each other.
const std::string& scratch_path() {
  static const std::string path =
      (std::filesystem::temp_directory_path() /
       ("sabodem-fuzz-record-log." + std::to_string(::getpid()) + ".log"))
          .string();
  return path;
}

[[noreturn]] void finding(const char* what, std::size_t a, std::size_t b) {
  std::fprintf(stderr, "fuzz_record_log: %s (%zu, %zu)\n", what, a, b);
  std::abort();
}

void write_input(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  // a full /tmp would otherwise show up as a reader bug
  if (!out) finding("cannot write the scratch log", size, 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = scratch_path();
  write_input(path, data, size);
  {
    sabodem::server::RecordLog log;
    if (log.open(path, /*writable=*/false)) {
      const std::size_t n = log.size();
      // an odd batch puts batch ends in the middle of the log as well as at its end
      constexpr std::size_t kBatch = 7;
      std::size_t records = 0;
      std::size_t payload_bytes = 0;
      for (std::size_t from = 0; from < n; from += kBatch) {
        const auto batch = log.read(from, kBatch);
        // records the index counted must be readable: a failure means it points past the data
        if (!batch) finding("read failed on an indexed record", from, n);
        const std::size_t want = n - from < kBatch ? n - from : kBatch;
        if (batch->size() != want) finding("short batch", batch->size(), want);
        for (const std::string& r : *batch) payload_bytes += r.size();
        records += batch->size();
      }
      if (records != n) finding("records read != size()", records, n);
      const auto past_end = log.read(n, kBatch);
      if (past_end && !past_end->empty()) finding("records past the end", past_end->size(), n);
      // every record came from the file, with at least its 8-byte frame around it
      if (payload_bytes + 8 * records > size) finding("more bytes read than stored", records, size);
      log.close();
    }
  }
  std::remove(path.c_str());
  return 0;
}
