#include "sabodem/engine/core/state_archive.h"

namespace sabodem {

Status ArchiveReader::bytes(void* out, std::size_t n, const char* what) {
  if (n > remaining()) return short_read(what);
  std::memcpy(out, p_, n);
  p_ += n;
  return {};
}

Status ArchiveReader::get(std::string& s, const char* what) {
  std::uint64_t n = 0;
  if (Status st = get(n, what); !st) return st;
  if (n > remaining()) return short_read(what);
  s.assign(p_, static_cast<std::size_t>(n));
  p_ += n;
  return {};
}

Status ArchiveReader::expect(const char* name) {
  std::string tag;
  if (Status s = get(tag, name); !s) return s;
  if (tag != name)
    return Error{ErrorCode::kInvalidArgument,
                 std::string("checkpoint: expected section '") + name + "', found '" +
                     tag.substr(0, 64) + "'",
                 "checkpoint"};
  return {};
}

Status ArchiveReader::short_read(const char* what) const {
  return Error{ErrorCode::kInvalidArgument,
               std::string("checkpoint: ends inside ") + what + " (" + std::to_string(remaining()) +
                   " bytes left)",
               "checkpoint"};
}

Status ArchiveReader::mismatch(const char* what) const {
  return Error{ErrorCode::kInvalidArgument,
               std::string("checkpoint: ") + what +
                   " differs from this scene's (written for another case or build)",
               "checkpoint"};
}

}  // namespace sabodem
