#pragma once
/// @file The master receiver's counters as lcmt_link_stats fields: totals, the authentication in
/// force, and every refusal by reason (unauthenticated, forged, replayed, out of order, out of
/// window, sequence, source, session, format). The reasons add up to master_rejects.
#include "laprob/telemetry/lcmtypes.hpp"
#include "laprob/teleop/decoder.hpp"
#include "laprob/teleop/wire.hpp"

namespace laprob::daemon {

/// Sets the master_* counters of `out` (not master_last_seq / master_age_s: those are the sample's).
void fill_master_link_stats(const teleop::DecoderState& decoder, teleop::wire::AuthKind auth, lcmt_link_stats& out);

}  // namespace laprob::daemon
