#include "sabodem/server/app/json_log_formatter.h"

#include <chrono>
#include <cstdio>
#include <ctime>

namespace sabodem::server {
namespace {

void append_escaped(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char u[8];
          std::snprintf(u, sizeof(u), "\\u%04x", c);
          out += u;
        } else {
          out += ch;  // UTF-8 passes through: messages quote file names and case text as is
        }
    }
  }
  out += '"';
}

// Job ids are "job-<ms>-<n>" and messages name them as "job <id>[ member <n>]: ..."
// (job_manager.cc, job_store.cc): the first such id is the line's job.
void job_fields(std::string& out, std::string_view m) {
  std::size_t at = 0;
  while ((at = m.find("job-", at)) != std::string_view::npos && at > 0 && m[at - 1] != ' ') ++at;
  if (at == std::string_view::npos) return;
  std::size_t end = at;
  while (end < m.size() && m[end] != ' ' && m[end] != ':' && m[end] != ',') ++end;
  out += ",\"job\":";
  append_escaped(out, m.substr(at, end - at));
  constexpr std::string_view kMember = " member ";
  if (m.compare(end, kMember.size(), kMember) == 0) {
    const std::size_t d = end + kMember.size();
    std::size_t e = d;
    while (e < m.size() && m[e] >= '0' && m[e] <= '9') ++e;
    if (e > d && e - d < 10) {
      out += ",\"member\":";
      out += m.substr(d, e - d);
    }
  }
}

}  // namespace

std::string json_log_line(std::string_view time_utc, std::string_view level,
                          std::string_view message) {
  std::string out = "{\"time\":";
  append_escaped(out, time_utc);
  out += ",\"level\":";
  append_escaped(out, level);
  out += ",\"msg\":";
  append_escaped(out, message);
  job_fields(out, message);
  out += '}';
  return out;
}

void JsonLogFormatter::format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) {
  using namespace std::chrono;
  const auto since = msg.time.time_since_epoch();
  const std::time_t secs = duration_cast<seconds>(since).count();
  const auto ms = duration_cast<milliseconds>(since).count() % 1000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char when[64];  // room for any year the int fields can hold
  std::snprintf(when, sizeof(when), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  const auto level = spdlog::level::to_string_view(msg.level);
  const std::string line = json_log_line(when, std::string_view(level.data(), level.size()),
                                         std::string_view(msg.payload.data(), msg.payload.size()));
  dest.append(line.data(), line.data() + line.size());
  dest.push_back('\n');
}

std::unique_ptr<spdlog::formatter> JsonLogFormatter::clone() const {
  return std::make_unique<JsonLogFormatter>();
}

}  // namespace sabodem::server
