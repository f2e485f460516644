// An append-only file of framed records: [u32 length][u32 crc32][payload]. A crash mid-write
// leaves at most one torn record at the end; opening the log again finds the last whole record
// and truncates after it, so what was written before is never lost or misread.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "engine/core/result.h"

namespace sabodem::server {

std::uint32_t crc32(const void* data, std::size_t n);

class RecordLog {
 public:
  RecordLog() = default;
  ~RecordLog();
  RecordLog(const RecordLog&) = delete;
  RecordLog& operator=(const RecordLog&) = delete;

  // Opens (creating if needed) and indexes the log; truncates a torn tail when writable.
  Status open(const std::string& path, bool writable);
  Status append(const std::string& payload);  // write(2) now; durable on the next sync()
  Status sync();                              // fdatasync
  void close();

  std::size_t size() const;  // records
  std::uint64_t bytes() const;
  // Reads records [from, from + max) (fewer at the end).
  Result<std::vector<std::string>> read(std::size_t from, std::size_t max) const;

 private:
  mutable std::mutex mu_;
  int fd_ = -1;
  std::string path_;
  std::vector<std::uint64_t> offsets_;  // start of each record
  std::uint64_t end_ = 0;
};

// Atomically replaces `path` with `content` (write tmp, fsync, rename, fsync the directory).
Status write_file_atomic(const std::string& path, const std::string& content);
Result<std::string> read_file(const std::string& path);

}  // namespace sabodem::server
