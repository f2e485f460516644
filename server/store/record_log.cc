#include "sabodem/server/store/record_log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sabodem::server {
namespace {

std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

Error io_error(const std::string& what, const std::string& path) {
  return Error{ErrorCode::kIo, what + " " + path + ": " + std::strerror(errno), ""};
}

bool read_exact(int fd, void* buf, std::size_t n, std::uint64_t off) {
  auto* p = static_cast<char*>(buf);
  while (n > 0) {
    const ssize_t r = ::pread(fd, p, n, static_cast<off_t>(off));
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
    off += static_cast<std::uint64_t>(r);
  }
  return true;
}

// A whole record at `off` of a file of `file_size` bytes: its length (its payload left in `buf`),
// or -1 with why not.
std::int64_t whole_record_at(int fd, std::uint64_t off, std::uint64_t file_size,
                             std::uint64_t max_len, std::string& buf, const char** why) {
  std::uint32_t head[2];
  if (off + 8 > file_size || !read_exact(fd, head, 8, off)) {
    *why = "a header cut off by the end of the file";
    return -1;
  }
  const std::uint64_t len = head[0];
  if (len > max_len || off + 8 + len > file_size) {
    *why = "a length past the end of the file";
    return -1;
  }
  buf.resize(len);
  if (len > 0 && !read_exact(fd, buf.data(), len, off + 8)) {
    *why = "a read error";
    return -1;
  }
  if (crc32(buf.data(), len) != head[1]) {
    *why = "a checksum mismatch";
    return -1;
  }
  return static_cast<std::int64_t>(len);
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = make_table();
  std::uint32_t c = 0xFFFFFFFFu;
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

RecordLog::~RecordLog() {
  close();
}

void RecordLog::close() {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status RecordLog::open(const std::string& path, bool writable) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ >= 0) ::close(fd_);
  path_ = path;
  offsets_.clear();
  damage_.clear();
  end_ = 0;
  fd_ = ::open(path.c_str(), writable ? (O_RDWR | O_CREAT | O_CLOEXEC) : (O_RDONLY | O_CLOEXEC),
               0600);
  if (fd_ < 0) {
    if (!writable && errno == ENOENT) return {};  // nothing stored yet: an empty log
    return io_error("cannot open", path);
  }
  struct stat st {};
  if (::fstat(fd_, &st) != 0) return io_error("cannot stat", path);
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    errno = EISDIR;
    return Error{ErrorCode::kIo, "not a regular file: " + path, ""};
  }
  const auto file_size = static_cast<std::uint64_t>(st.st_size);
  std::string buf;
  std::uint64_t largest = 0;
  auto record_at = [&](std::uint64_t off, std::uint64_t max_len, const char** why) {
    return whole_record_at(fd_, off, file_size, max_len, buf, why);
  };
  std::uint64_t off = 0;
  while (off < file_size) {
    const char* why = "";
    const std::int64_t len = record_at(off, 1u << 30, &why);
    if (len >= 0) {
      offsets_.push_back(off);
      largest = std::max<std::uint64_t>(largest, static_cast<std::uint64_t>(len));
      off += 8 + static_cast<std::uint64_t>(len);
      continue;
    }
    // Look for the next whole record. Candidates are held to the sizes this log writes (twice
    // the largest seen, at least 4 KiB) and must not be empty, so that scanning garbage or a
    // zero-filled block stays linear and cannot invent records.
    const std::uint64_t cap = std::max<std::uint64_t>(4096, 2 * largest);
    // Scanned in windows of 1 MiB read at once (a read per candidate byte made 4 MiB of damage
    // cost 12 s); windows overlap by a header so that one across their edge is seen.
    constexpr std::uint64_t kWindow = 1u << 20;
    std::uint64_t next = off + 1;
    bool found = false;
    std::string win;
    while (!found && next + 8 <= file_size) {
      const std::uint64_t n = std::min<std::uint64_t>(kWindow, file_size - next);
      win.resize(n);
      // a read error is not the end of the file: a writer would cut good records after it
      if (!read_exact(fd_, win.data(), n, next)) return io_error("cannot read", path);
      std::uint64_t k = 0;
      for (; k + 8 <= n; ++k) {
        std::uint32_t head[2];
        std::memcpy(head, win.data() + k, 8);
        const std::uint64_t size = head[0];
        if (size == 0 || size > cap || next + k + 8 + size > file_size) continue;
        const char* ignored = "";
        const bool whole = k + 8 + size <= n ? crc32(win.data() + k + 8, size) == head[1]
                                             : record_at(next + k, cap, &ignored) >= 0;
        if (whole) {
          found = true;
          break;
        }
      }
      next += found ? k : (n >= 8 ? n - 7 : n);
    }
    if (!found) next = file_size;
    const bool tail = next == file_size;
    if (tail && writable && std::string(why) != "a checksum mismatch") {
      // torn by a crash mid-write: never acknowledged; the writer goes on from the last whole
      // record
      if (::ftruncate(fd_, static_cast<off_t>(off)) != 0) return io_error("cannot truncate", path);
      end_ = off;
      return {};
    }
    damage_.push_back({off, next - off, offsets_.size(), why});
    off = next;
  }
  end_ = off;
  return {};
}

Status RecordLog::follow(const std::string& path) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    path_ = path;
    offsets_.clear();
    damage_.clear();
    end_ = 0;
  }
  return refresh();
}

Status RecordLog::refresh() {
  std::lock_guard<std::mutex> lock(mu_);
  // opened again by path at every call: the file may have been replaced (a task that runs again
  // writes it anew), and on a network file system a fresh open is what shows another node's
  // latest writes
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT ? Status{} : io_error("cannot open", path_);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return io_error("cannot stat", path_);
  }
  const auto file_size = static_cast<std::uint64_t>(st.st_size);
  struct stat old {};
  const bool same_file =
      fd_ >= 0 && ::fstat(fd_, &old) == 0 && old.st_ino == st.st_ino && old.st_dev == st.st_dev;
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  if (!same_file || file_size < end_) {
    // another file, or this one cut shorter: what was indexed is not there any more
    offsets_.clear();
    damage_.clear();
    end_ = 0;
  }
  // a stretch open() took for damage at the end may have been a record being written
  if (!damage_.empty() && damage_.back().offset + damage_.back().bytes == end_) {
    end_ = damage_.back().offset;
    damage_.pop_back();
  }
  std::string buf;
  const char* why = "";
  while (end_ < file_size) {
    const std::int64_t len = whole_record_at(fd_, end_, file_size, 1u << 30, buf, &why);
    if (len < 0) break;
    offsets_.push_back(end_);
    end_ += 8 + static_cast<std::uint64_t>(len);
  }
  return {};
}

Status RecordLog::append(const std::string& payload) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ < 0) return Error{ErrorCode::kIo, "log not open: " + path_, ""};
  std::string rec(8 + payload.size(), '\0');
  const std::uint32_t head[2] = {static_cast<std::uint32_t>(payload.size()),
                                 crc32(payload.data(), payload.size())};
  std::memcpy(rec.data(), head, 8);
  std::memcpy(rec.data() + 8, payload.data(), payload.size());
  std::size_t done = 0;
  while (done < rec.size()) {
    const ssize_t w =
        ::pwrite(fd_, rec.data() + done, rec.size() - done, static_cast<off_t>(end_ + done));
    if (w < 0) {
      if (errno == EINTR) continue;
      return io_error("cannot write", path_);
    }
    done += static_cast<std::size_t>(w);
  }
  offsets_.push_back(end_);
  end_ += rec.size();
  return {};
}

Status RecordLog::sync() {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ >= 0 && ::fdatasync(fd_) != 0) return io_error("cannot sync", path_);
  return {};
}

Status RecordLog::truncate(std::size_t records) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ < 0) return Error{ErrorCode::kIo, "log not open: " + path_, ""};
  if (records >= offsets_.size() && damage_.empty()) return {};
  records = std::min(records, offsets_.size());
  // the end of the last record kept: a damaged stretch after it goes too
  std::uint64_t cut = 0;
  if (records > 0) {
    std::uint32_t len = 0;
    if (!read_exact(fd_, &len, 4, offsets_[records - 1])) return io_error("cannot read", path_);
    cut = offsets_[records - 1] + 8 + len;
  }
  if (::ftruncate(fd_, static_cast<off_t>(cut)) != 0) return io_error("cannot truncate", path_);
  if (records < offsets_.size()) offsets_.resize(records);
  end_ = cut;
  std::erase_if(damage_, [&](const LogDamage& d) { return d.offset >= cut; });
  return {};
}

std::size_t RecordLog::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return offsets_.size();
}

std::uint64_t RecordLog::bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return end_;
}

Result<std::vector<std::string>> RecordLog::read(std::size_t from, std::size_t max) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> out;
  for (std::size_t i = from; i < offsets_.size() && out.size() < max; ++i) {
    // the length from the header: a damaged stretch may lie between two records
    const std::uint64_t off = offsets_[i];
    std::uint32_t len = 0;
    std::string rec;
    if (!read_exact(fd_, &len, 4, off)) return Error{ErrorCode::kIo, "cannot read " + path_, ""};
    rec.resize(len);
    if (len > 0 && !read_exact(fd_, rec.data(), len, off + 8))
      return Error{ErrorCode::kIo, "cannot read " + path_, ""};
    out.push_back(std::move(rec));
  }
  return out;
}

Status write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return io_error("cannot create", tmp);
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      return io_error("cannot write", tmp);
    }
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    return io_error("cannot sync", tmp);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) return io_error("cannot rename", tmp);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return {};
}

Result<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIo, "cannot open " + path, ""};
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace sabodem::server
