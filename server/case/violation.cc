#include "sabodem/server/case/violation.h"

#include <sstream>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace sabodem::server {
namespace {

// The rich error model (google.rpc.Status in the grpc-status-details-bin trailer): the text for
// people, the details for programs.
grpc::Status with_detail(grpc::StatusCode code, const std::string& msg,
                         const google::protobuf::Message* detail) {
  if (!detail) return {code, msg};
  google::rpc::Status st;
  st.set_code(static_cast<int>(code));
  st.set_message(msg);
  st.add_details()->PackFrom(*detail);
  return {code, msg, st.SerializeAsString()};
}

}  // namespace

grpc::Status to_grpc_status(const Error& e) {
  const std::string msg = e.to_string();
  switch (e.code) {
    case ErrorCode::kInvalidArgument: {
      if (e.field.empty()) return {grpc::StatusCode::INVALID_ARGUMENT, msg};
      return invalid_argument({{e.field, e.message}}, msg);
    }
    case ErrorCode::kLimitExceeded: {
      google::rpc::QuotaFailure q;
      auto* v = q.add_violations();
      v->set_subject(e.field);
      v->set_description(e.message);
      return with_detail(grpc::StatusCode::RESOURCE_EXHAUSTED, msg, &q);
    }
    case ErrorCode::kCancelled:
      return {grpc::StatusCode::CANCELLED, msg};
    case ErrorCode::kInstability:
      return {grpc::StatusCode::FAILED_PRECONDITION, msg};
    case ErrorCode::kFailedPrecondition:
      return {grpc::StatusCode::FAILED_PRECONDITION, msg};
    case ErrorCode::kAlreadyExists: {
      google::rpc::ResourceInfo r;
      r.set_resource_type("sabodem.v1.Job");
      r.set_resource_name(e.field);  // the job that holds the name
      r.set_description(e.message);
      return with_detail(grpc::StatusCode::ALREADY_EXISTS, e.message, &r);
    }
    case ErrorCode::kNotFound:
      return {grpc::StatusCode::NOT_FOUND, msg};
    case ErrorCode::kIo:
      return {grpc::StatusCode::UNAVAILABLE, msg};
    case ErrorCode::kInternal:
      return {grpc::StatusCode::INTERNAL, msg};
  }
  return {grpc::StatusCode::UNKNOWN, msg};
}

grpc::Status invalid_argument(const std::vector<Violation>& v, const std::string& message) {
  std::string msg = message;
  if (msg.empty()) {
    std::ostringstream os;
    os << "invalid case (" << v.size() << (v.size() == 1 ? " problem" : " problems") << "):";
    for (const Violation& x : v) os << "\n  " << x.field << ": " << x.description;
    msg = os.str();
  }
  google::rpc::BadRequest br;
  for (const Violation& x : v) {
    auto* fv = br.add_field_violations();
    fv->set_field(x.field);
    fv->set_description(x.description);
  }
  return with_detail(grpc::StatusCode::INVALID_ARGUMENT, msg, &br);
}

}  // namespace sabodem::server
