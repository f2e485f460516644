// What the CLI's commands share: the Ctrl-C flag, messages and exit codes, files, and the
// download of a job's results folder (`fetch`, and every point of a `sweep`).
#pragma once

#include <google/protobuf/message.h>

#include <atomic>
#include <cstddef>
#include <string>

#include "sabodem/client/connection.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::cli {

extern std::atomic<bool> g_interrupted;  // set by SIGINT

bool is_final(v1::JobState s);
int state_exit(v1::JobState s);  // the exit code a job's final state stands for
// Prints "sabodem: msg" on stderr and returns code.
int fail(int code, const std::string& msg);
bool read_text(const std::string& path, std::string* out, std::string* err);
// proto3 JSON with counts as numbers (server/case/proto_json.h)
std::string json_of(const google::protobuf::Message& m, bool pretty = true);
std::string random_request_id();

// Downloads job id's results folder into dir (created), never writing outside it whatever
// names the server sends. Returns kOk and the files written, or the exit code of the failure
// (its message printed).
int download_results(Connection& c, const std::string& id, const std::string& dir,
                     std::size_t* files);

}  // namespace sabodem::cli
