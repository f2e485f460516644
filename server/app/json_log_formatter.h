// Logs as JSON lines (--log-format json) for log collectors (journald's JSON export, Loki,
// Elasticsearch): one object per line with the time (UTC, ISO 8601, milliseconds), the level,
// the message, and the job and ensemble member it is about when the message names them, so
// that "every line of job X" is a field match rather than a text search.
#pragma once

#include <spdlog/formatter.h>

#include <memory>
#include <string>
#include <string_view>

namespace sabodem::server {

class JsonLogFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override;
  std::unique_ptr<spdlog::formatter> clone() const override;
};

// One log line as JSON (without the newline): what format() writes, for a message at a time.
std::string json_log_line(std::string_view time_utc, std::string_view level,
                          std::string_view message);

}  // namespace sabodem::server
