// A non-blocking ISO 15765-2 (ISO-TP) endpoint: both halves of one connection — it sends
// on `tx_id` and receives on `rx_id` — over classic CAN (8-byte frames) or CAN FD (TX_DL
// 8..64), polled from the caller's loop like the SDO client:
//   start_send(bytes)   begin sending a message (the caller's span, kept until done)
//   poll(now, out)      the next frame to send, when one is due (call until false)
//   on_frame(frame)     a frame from the bus; only `rx_id` is looked at
//   message()           the message received, until release_message()
//   next_due_us()       when poll next has work (for a caller that sleeps)
// A frame poll returns counts as sent: when the port's queue is full the caller keeps it
// and sends it again before polling on, then may say when it left with confirm_sent
// (tests/vm/isotp_peer.cpp and host ImageUploader do).
// Frames: isotp_frame.hpp. Normal addressing only. Messages of 1..2^32 − 1 bytes (the
// 32-bit FF_DL escape above 4095); the receiver holds at most `RxCapacity` bytes.
//
// Timing (ISO 15765-2, 9.8.2), supervised from poll's clock:
//   N_Bs  sender: from a frame that asks for a flow control (FF, last CF of a block, or
//         after a WAIT) to the FC                    → IsoTpError::timeout_bs
//   N_Cr  receiver: from its FC or the last CF to the next CF  → IsoTpError::timeout_cr
//   N_As, N_Ar (transmit confirmation): not supervised here — poll hands the frame to the
//         caller, whose non-blocking port says at once whether it was queued. A caller
//         whose frame leaves later than poll's clock (a full queue, a preempted process)
//         reports when with confirm_sent, and the timers below count from then.
//   STmin the sender never sends two CFs closer than the receiver's STmin (and the local
//         `min_cf_gap_us`); the receiver asks for its own `st_min`.
// A receiver that is not ready (set_receive_ready(false), or a message not yet released)
// answers a first frame, or the end of a block, with FC WAIT every `wait_period_us` and
// gives up after `max_wait_frames` of them; a sender accepts `max_wait_frames` WAITs in a
// row before it gives up.
//
// Unexpected frames (ISO 15765-2, 9.8.3): an SF or FF during a reception ends it (error
// unexpected_frame) and starts the new one; a CF while none is awaited, an FC while none
// is awaited, an unknown PCI type, an SF or FF of invalid length are ignored (and counted).
//
// No heap, no exceptions: the receive buffer is in the object (IsoTpEndpoint<N>).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pvg/can/isotp_frame.hpp"
#include "pvg/hal/can.hpp"
#include "pvg/hal/clock.hpp"

namespace pvg::can {

// What ended a message, either half. Each value names the ISO 15765-2 N_Result it is.
enum class IsoTpError : std::uint8_t {
  none = 0,
  timeout_bs,          // sender: no flow control within N_Bs (N_TIMEOUT_Bs)
  timeout_cr,          // receiver: no consecutive frame within N_Cr (N_TIMEOUT_Cr)
  wrong_sequence,      // receiver: a CF with the wrong sequence number (N_WRONG_SN)
  invalid_flow_status, // sender: an FC whose flow status is reserved (N_INVALID_FS)
  overflow,            // sender: the receiver answered OVFLW (N_BUFFER_OVFLW)
  too_large,           // receiver: an FF_DL above RxCapacity; it answered OVFLW (N_BUFFER_OVFLW)
  wait_limit,          // sender: more than max_wait_frames WAITs in a row; receiver: it sent
                       // max_wait_frames WAITs and was still not ready (N_WFT_OVRN)
  unexpected_frame,    // receiver: an SF or FF arrived during a reception, which it ended (N_UNEXP_PDU)
  message_dropped,     // receiver: an SF arrived while the previous message was not released
};

// Why start_send refused (nothing is sent).
enum class IsoTpStartError : std::uint8_t {
  ok = 0,
  busy,      // a message is being sent
  empty,     // 0 bytes: ISO-TP has no empty message
  too_long,  // above 2^32 − 1 bytes (FF_DL's range)
  bad_config,  // the configuration fails is_valid (IsoTpConfig)
};

enum class IsoTpTxState : std::uint8_t { idle, sending, done, failed };
enum class IsoTpRxState : std::uint8_t { idle, receiving, complete };

struct IsoTpConfig {
  std::uint32_t tx_id = 0;            // frames this endpoint sends (data, and its FCs)
  std::uint32_t rx_id = 0;            // frames it receives (the peer's data and FCs)
  bool extended_ids = false;          // 29-bit identifiers
  bool fd = false;                    // CAN FD frames (both directions)
  std::uint8_t tx_dl = 8;             // CAN_DL of full frames sent: 8, or with fd 12..64 (an FD length)
  bool bit_rate_switch = false;       // FD: BRS on every frame sent
  bool padding = true;                // pad short frames: classic to 8, FD to the next FD length
  std::uint8_t padding_byte = isotp::kDefaultPadding;
  std::uint8_t block_size = 0;        // BS asked of the sender: CFs per FC (0: one FC per message)
  std::uint8_t st_min = 0;            // STmin asked of the sender, raw (isotp::st_min_raw)
  std::uint32_t min_cf_gap_us = 0;    // sender: CFs at least this far apart whatever the FC says [µs]
  std::uint32_t n_bs_us = 1'000'000;  // N_Bs [µs] (ISO default 1000 ms)
  std::uint32_t n_cr_us = 1'000'000;  // N_Cr [µs] (ISO default 1000 ms)
  std::uint8_t max_wait_frames = 10;  // N_WFTmax, both halves
  std::uint32_t wait_period_us = 100'000;  // receiver not ready: FC WAIT this often (< the peer's N_Bs) [µs]
};

// True when the configuration can work: tx_dl 8 (classic), or with fd an FD length ≥ 8;
// identifiers within their format; distinct tx and rx ids.
bool is_valid(const IsoTpConfig& c) noexcept;

struct IsoTpCounters {
  std::uint32_t sent = 0;        // messages sent whole
  std::uint32_t received = 0;    // messages received whole
  std::uint32_t tx_failed = 0;   // messages the sender gave up
  std::uint32_t rx_failed = 0;   // receptions ended by an error
  std::uint32_t ignored = 0;     // frames on rx_id ignored (unexpected CF/FC, bad PCI or length)
  std::uint32_t wait_sent = 0;   // FC WAIT frames sent
  std::uint32_t wait_received = 0;
};

// The state machine over a caller-supplied receive buffer; IsoTpEndpoint<N> owns one.
class IsoTpLink {
 public:
  IsoTpLink(const IsoTpConfig& config, std::span<std::uint8_t> rx_buffer) noexcept;

  IsoTpStartError start_send(std::span<const std::uint8_t> bytes) noexcept;
  // Ends the message being sent (state failed, error none): nothing more is sent for it.
  void cancel_send() noexcept;

  bool poll(hal::Micros now_us, hal::CanFrame& out) noexcept;
  // Transmit confirmation: the frame poll last handed out left at `now_us` (≥ the poll's
  // time). ISO 15765-2 counts STmin from the end of the previous CF, and N_Bs / N_Cr from
  // the frame that starts them, so the sender's or receiver's timer moves to this time.
  // Optional: without it the timers count from poll's time, which is exact for a caller
  // whose port queues the frame in that same instant.
  void confirm_sent(hal::Micros now_us) noexcept;
  void on_frame(const hal::CanFrame& frame) noexcept;
  // When poll next has something to do unless a frame arrives first: a frame due, the
  // next CF after STmin, a timeout, the next WAIT; kNothingDue when idle. A caller that
  // sleeps until then (or a frame) keeps STmin to its clock's resolution.
  static constexpr hal::Micros kNothingDue = ~hal::Micros{0};
  hal::Micros next_due_us() const noexcept;

  IsoTpTxState tx_state() const noexcept { return tx_state_; }
  IsoTpError tx_error() const noexcept { return tx_error_; }  // why the last send failed
  std::size_t tx_bytes() const noexcept { return tx_pos_; }    // handed out so far
  bool sending() const noexcept { return tx_state_ == IsoTpTxState::sending; }

  IsoTpRxState rx_state() const noexcept { return rx_state_; }
  IsoTpError rx_error() const noexcept { return rx_error_; }  // the last reception error
  std::uint32_t rx_expected() const noexcept { return rx_length_; }  // FF_DL of the current one
  // The message received (empty unless rx_state() is complete). It stays, and further
  // first frames are answered with WAIT, until release_message().
  std::span<const std::uint8_t> message() const noexcept;
  void release_message() noexcept;
  // A receiver not ready (e.g. its flash busy) answers first frames and block ends with WAIT.
  void set_receive_ready(bool ready) noexcept { ready_ = ready; }

  const IsoTpCounters& counters() const noexcept { return counters_; }
  const IsoTpConfig& config() const noexcept { return config_; }
  std::size_t rx_capacity() const noexcept { return rx_buffer_.size(); }

 private:
  enum class TxStep : std::uint8_t {
    idle,
    single,        // the SF is due
    first,         // the FF is due
    await_fc,      // FF or a block's last CF sent; an FC is awaited
    consecutive,   // CFs are due, STmin apart
  };
  enum class FcDue : std::uint8_t { none, cts, wait, overflow };
  enum class LastOut : std::uint8_t { none, sender, receiver };  // whose frame poll last handed out

  bool poll_receiver(hal::Micros now_us, hal::CanFrame& out) noexcept;
  bool poll_sender(hal::Micros now_us, hal::CanFrame& out) noexcept;
  void on_single(const hal::CanFrame& f) noexcept;
  void on_first(const hal::CanFrame& f) noexcept;
  void on_consecutive(const hal::CanFrame& f) noexcept;
  void on_flow_control(const hal::CanFrame& f) noexcept;
  void fail_tx(IsoTpError e) noexcept;
  void fail_rx(IsoTpError e) noexcept;
  bool receiver_ready() const noexcept { return ready_ && rx_state_ != IsoTpRxState::complete; }
  void accept_first(const hal::CanFrame& f) noexcept;  // a checked FF into the buffer
  void owe_flow_control() noexcept;  // CTS when ready, else WAIT (or give up)
  hal::CanFrame new_frame() const noexcept;
  void finish_frame(hal::CanFrame& f, std::uint8_t used) const noexcept;

  IsoTpConfig config_;
  std::span<std::uint8_t> rx_buffer_;
  IsoTpCounters counters_{};
  LastOut last_out_ = LastOut::none;

  // Sender.
  IsoTpTxState tx_state_ = IsoTpTxState::idle;
  IsoTpError tx_error_ = IsoTpError::none;
  TxStep tx_step_ = TxStep::idle;
  std::span<const std::uint8_t> tx_data_{};
  std::size_t tx_pos_ = 0;             // bytes handed out
  std::uint8_t tx_sn_ = 0;             // sequence number of the next CF
  std::uint8_t tx_block_left_ = 0;     // CFs left in this block (0 with tx_bs_ 0: unlimited)
  std::uint8_t tx_bs_ = 0;             // the receiver's block size
  std::uint32_t tx_gap_us_ = 0;        // the receiver's STmin, or min_cf_gap_us if larger
  std::uint8_t tx_waits_ = 0;          // WAITs in a row
  bool tx_timer_restart_ = false;      // an FC arrived: N_Bs or the gap counts from the next poll
  bool tx_cf_immediate_ = false;       // the first CF after an FC goes at once
  hal::Micros tx_since_us_ = 0;        // last frame sent (N_Bs, STmin)

  // Receiver.
  IsoTpRxState rx_state_ = IsoTpRxState::idle;
  IsoTpError rx_error_ = IsoTpError::none;
  bool ready_ = true;
  FcDue fc_due_ = FcDue::none;
  bool rx_awaiting_cf_ = false;        // N_Cr runs
  bool rx_awaiting_ready_ = false;     // an FC is owed but the receiver is not ready
  bool rx_timer_restart_ = false;      // a frame arrived: N_Cr (or the WAIT period) from the next poll
  hal::Micros rx_since_us_ = 0;
  std::uint8_t rx_dl_ = isotp::kClassicDl;  // the sender's CAN_DL, from its FF
  std::uint32_t rx_length_ = 0;
  std::size_t rx_pos_ = 0;
  std::uint8_t rx_sn_ = 0;             // expected sequence number
  std::uint8_t rx_block_left_ = 0;
  std::uint8_t rx_waits_ = 0;
  hal::CanFrame pending_first_{};      // an FF that arrived while a message was held
  bool pending_first_valid_ = false;
};

namespace detail {
// Constructed before IsoTpLink, which keeps a span of it.
template <std::size_t N>
struct IsoTpStorage {
  std::array<std::uint8_t, N> rx_buffer{};
};
}  // namespace detail

// An endpoint with its receive buffer of `RxCapacity` bytes.
template <std::size_t RxCapacity>
class IsoTpEndpoint : private detail::IsoTpStorage<RxCapacity>, public IsoTpLink {
  static_assert(RxCapacity >= 1, "an ISO-TP receiver holds at least one byte");

 public:
  explicit IsoTpEndpoint(const IsoTpConfig& config) noexcept
      : detail::IsoTpStorage<RxCapacity>{}, IsoTpLink(config, this->rx_buffer) {}
  IsoTpEndpoint(const IsoTpEndpoint&) = delete;  // the link points into the buffer
  IsoTpEndpoint& operator=(const IsoTpEndpoint&) = delete;
};

}  // namespace pvg::can
