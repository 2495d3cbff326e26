// Compile-only check: the whole protocol API instantiated the way the firmware uses it (float32),
// under the firmware's warning flags plus -Wsign-conversion -Wpedantic -Wold-style-cast, with
// -fno-exceptions -fno-rtti. Built as an object library on the host, and cross-compiled for the
// Cortex-M4F by the test protocol.cortex_m4_float_only (no double-precision helper may appear).

#include "laprob/protocol/protocol.hpp"

namespace laprob::protocol::firmware_check {

/// One node's CAN endpoint, as the firmware holds it (static storage, no heap).
struct Endpoint {
  Receiver rx{Role::kNode, kDefaultNodeId};
  Transmitter tx{Role::kNode, kDefaultNodeId};
};

Endpoint g_endpoint;  // NOLINT: a firmware-style static

/// One received frame: check, decode, answer. Returns the receive status as an int.
int on_frame(const CanFrame& in, CanFrame& out);
int on_frame(const CanFrame& in, CanFrame& out) {
  const RxResult r = g_endpoint.rx.receive(in);
  if (!r.accepted()) {
    return static_cast<int>(r.status);
  }
  switch (r.msg) {
    case MsgId::kSetpoint: {
      Setpoint<float> sp;
      (void)unpack(in, sp);
      JointState<float> js{sp.pitch_rad, sp.yaw_rad, sp.thrust_m, sp.grip_rad};
      (void)g_endpoint.tx.encode(js, out);
      break;
    }
    case MsgId::kModeCommand: {
      ModeCommand mc;
      (void)unpack(in, mc);
      Heartbeat hb;
      hb.state = mc.command == Command::kEStop ? WristState::kEStop : WristState::kDisabled;
      hb.fault_bits = fault_bit(FaultCode::kCommError);
      (void)g_endpoint.tx.encode(hb, out);
      break;
    }
    case MsgId::kParamWrite: {
      ParamWrite pw;
      (void)unpack(in, pw);
      ParamResponse resp;
      resp.status = check_parameter_write(pw.param_id, pw.value);
      resp.param_id = pw.param_id;
      resp.value = pw.value;
      resp.access = ParamAccess::kWrite;
      (void)g_endpoint.tx.encode(resp, out);
      break;
    }
    case MsgId::kParamReadRequest: {
      ParamReadRequest req;
      (void)unpack(in, req);
      const ParamDef* p = find_parameter(req.param_id);
      ParamResponse resp;
      resp.status = p != nullptr ? ParamStatus::kOk : ParamStatus::kUnknownParameter;
      resp.param_id = req.param_id;
      resp.value = p != nullptr ? p->default_value : 0.0f;
      (void)g_endpoint.tx.encode(resp, out);
      break;
    }
    default:
      break;
  }
  return 0;
}

/// The periodic telemetry of one control cycle.
int on_cycle(float q, float i, float f, CanFrame* frames);
int on_cycle(float q, float i, float f, CanFrame* frames) {
  int saturated = 0;
  TipForce<float> tf;
  tf.status = ForceStatus::kValid;
  tf.fx_N = f;
  tf.fy_N = -f;
  tf.fz_N = 0.5f * f;
  saturated += g_endpoint.tx.encode(tf, frames[0]).status == PackStatus::kSaturated ? 1 : 0;
  MotorPosition<float> mp;
  mp.q_m = {q, -q, 2.0f * q, 0.0f};
  saturated += g_endpoint.tx.encode(mp, frames[1]).status == PackStatus::kSaturated ? 1 : 0;
  MotorCurrent<float> mc;
  mc.i_A = {i, -i, 0.25f * i, 0.0f};
  saturated += g_endpoint.tx.encode(mc, frames[2]).status == PackStatus::kSaturated ? 1 : 0;
  Version v;
  v.protocol_major = kProtocolVersionMajor;
  v.protocol_minor = kProtocolVersionMinor;
  v.git_hash = 0xABCDEFu;
  saturated += g_endpoint.tx.encode(v, frames[3]).frame_written() ? 0 : 1;
  // The host's side compiles with float too.
  Transmitter host_tx{Role::kHost, kDefaultNodeId};
  Setpoint<float> sp{q, q, 0.006f, 0.1f};
  saturated += host_tx.encode(sp, frames[4]).status == PackStatus::kSaturated ? 1 : 0;
  Receiver host_rx{Role::kHost, kDefaultNodeId};
  TipForce<float> back;
  if (host_rx.receive(frames[0]).accepted() && unpack(frames[0], back)) {
    saturated += back.fx_N > 0.0f ? 1 : 0;
  }
  return saturated;
}

}  // namespace laprob::protocol::firmware_check
