#include "laprob/daemon/master_link_stats.hpp"

namespace laprob::daemon {

void fill_master_link_stats(const teleop::DecoderState& d, teleop::wire::AuthKind auth, lcmt_link_stats& out) {
  using teleop::wire::DecodeStatus;
  const auto n = [&](DecodeStatus s) { return static_cast<std::int64_t>(d.count(s)); };
  out.master_rx = static_cast<std::int64_t>(d.received);
  out.master_accepted = static_cast<std::int64_t>(d.accepted());
  out.master_rejects = static_cast<std::int64_t>(d.dropped());
  out.master_auth = static_cast<std::int8_t>(auth);
  out.master_reject_unauthenticated = n(DecodeStatus::kAuthKindMismatch);
  out.master_reject_auth_failed = n(DecodeStatus::kAuthFailed);
  out.master_reject_replayed = n(DecodeStatus::kReplayed);
  out.master_reject_out_of_order = n(DecodeStatus::kOutOfOrder);
  out.master_reject_out_of_window = n(DecodeStatus::kOutOfWindow);
  out.master_reject_sequence = n(DecodeStatus::kSequenceJump) + n(DecodeStatus::kTimestampBackwards);
  out.master_reject_source = n(DecodeStatus::kWrongSource);
  out.master_reject_session = n(DecodeStatus::kWrongSession);
  // Everything else is the datagram's form or content.
  out.master_reject_format = out.master_rejects - out.master_reject_unauthenticated - out.master_reject_auth_failed -
                             out.master_reject_replayed - out.master_reject_out_of_order -
                             out.master_reject_out_of_window - out.master_reject_sequence - out.master_reject_source -
                             out.master_reject_session;
}

}  // namespace laprob::daemon
