// An append-only file of framed records: [u32 length][u32 crc32][payload]. A crash mid-write
// leaves at most one torn record at the end; the writer that opens the log again to go on
// appending drops it (it was never acknowledged). Damage anywhere else (a flipped bit, a
// clobbered block) is skipped, never truncated: the reader finds the next whole record after it,
// reads on, and reports what it skipped, so one bad record costs that record only.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"

namespace sabodem::server {

std::uint32_t crc32(const void* data, std::size_t n);

// A stretch of a log that holds no readable record.
struct LogDamage {
  std::uint64_t offset = 0, bytes = 0;
  std::size_t first_record = 0;  // the index the first lost record would have had
  std::string detail;            // "checksum mismatch", "length past the end"
};

class RecordLog {
 public:
  RecordLog() = default;
  ~RecordLog();
  RecordLog(const RecordLog&) = delete;
  RecordLog& operator=(const RecordLog&) = delete;

  // Opens (creating if needed) and indexes the log. Writable: a torn last record is cut off.
  // Read-only: the file is never changed; a missing file is an empty log.
  Status open(const std::string& path, bool writable);
  // A reader of a log another process appends to. follow() indexes it from its start (a missing
  // file is an empty log, opened once it exists); refresh() opens it again by path and indexes
  // the records written since, reading only past the last one it knows, so that following a log
  // costs its new bytes, not a rescan. A file replaced or cut shorter is indexed again from its
  // start. Both stop at the first record that is not whole (being written, or damaged: open()
  // reads past damage once the writer has finished).
  Status follow(const std::string& path);
  Status refresh();
  const std::vector<LogDamage>& damage() const { return damage_; }
  Status append(const std::string& payload);  // write(2) now; durable on the next sync()
  Status sync();                              // fdatasync
  // The writer drops every record from `records` on (a resumed job whose log holds damage past
  // its checkpoint regenerates them). Readers never truncate.
  Status truncate(std::size_t records);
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
  std::vector<LogDamage> damage_;
};

// Atomically replaces `path` with `content` (write tmp, fsync, rename, fsync the directory).
Status write_file_atomic(const std::string& path, const std::string& content);
Result<std::string> read_file(const std::string& path);

}  // namespace sabodem::server
