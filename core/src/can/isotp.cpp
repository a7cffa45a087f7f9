// The ISO-TP endpoint's two state machines (isotp.hpp; the frames are isotp_frame.hpp's).
#include "pvg/can/isotp.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

namespace pvg::can {

namespace {
using namespace isotp;

constexpr bool is_fd_length(std::uint8_t n) noexcept {
  for (std::uint8_t l : hal::kFdLengths) {
    if (l == n) return true;
  }
  return false;
}

// Time since `since_us`; 0 when it lies ahead (a transmit confirmation later than the
// poll that follows it), so that no timer expires by an unsigned wrap.
constexpr hal::Micros elapsed_us(hal::Micros now_us, hal::Micros since_us) noexcept {
  return now_us > since_us ? now_us - since_us : 0;
}

constexpr bool id_fits(std::uint32_t id, bool extended) noexcept {
  return id <= (extended ? hal::kMaxExtendedId : hal::kMaxStandardId);
}

// A first frame's length field: FF_DL and how many PCI bytes carry it.
struct FirstFrameHeader {
  std::uint32_t length = 0;
  std::uint8_t pci_bytes = 0;
  bool valid = false;
};

// The FF's CAN_DL is the sender's TX_DL (`dl`): classic 8, FD one of its lengths ≥ 8.
FirstFrameHeader parse_first(const hal::CanFrame& f, std::uint8_t dl) noexcept {
  FirstFrameHeader h;
  const std::uint32_t short_length = (std::uint32_t{low_nibble(f.data[0])} << 8) | f.data[1];
  if (short_length != 0) {
    h.length = short_length;
    h.pci_bytes = 2;
  } else {
    h.length = (std::uint32_t{f.data[2]} << 24) | (std::uint32_t{f.data[3]} << 16) |
               (std::uint32_t{f.data[4]} << 8) | std::uint32_t{f.data[5]};
    h.pci_bytes = 6;
    if (h.length <= kMax12BitLength) return h;  // the escape only for FF_DL > 4095
  }
  h.valid = h.length >= min_first_frame_length(dl);
  return h;
}
}  // namespace

bool is_valid(const IsoTpConfig& c) noexcept {
  if (!id_fits(c.tx_id, c.extended_ids) || !id_fits(c.rx_id, c.extended_ids)) return false;
  if (c.tx_id == c.rx_id) return false;
  if (!c.fd) return c.tx_dl == kClassicDl && !c.bit_rate_switch;
  return c.tx_dl >= kClassicDl && is_fd_length(c.tx_dl);
}

IsoTpLink::IsoTpLink(const IsoTpConfig& config, std::span<std::uint8_t> rx_buffer) noexcept
    : config_(config), rx_buffer_(rx_buffer) {}

// ---- Frames out ----

hal::CanFrame IsoTpLink::new_frame() const noexcept {
  hal::CanFrame f;
  f.id = config_.tx_id;
  f.extended = config_.extended_ids;
  f.fd = config_.fd;
  f.bit_rate_switch = config_.fd && config_.bit_rate_switch;
  f.data.fill(config_.padding_byte);
  return f;
}

// `used` bytes are written; the frame's length: classic 8 when padding, else `used`; FD
// the next FD length (mandatory above 8), and at least 8 when padding.
void IsoTpLink::finish_frame(hal::CanFrame& f, std::uint8_t used) const noexcept {
  if (config_.padding) used = std::max(used, kClassicDl);
  f.length = config_.fd ? hal::fd_length_for(used) : used;
}

IsoTpStartError IsoTpLink::start_send(std::span<const std::uint8_t> bytes) noexcept {
  if (sending()) return IsoTpStartError::busy;
  if (!is_valid(config_)) return IsoTpStartError::bad_config;
  if (bytes.empty()) return IsoTpStartError::empty;
  if constexpr (sizeof(std::size_t) > sizeof(std::uint32_t)) {
    if (bytes.size() > std::numeric_limits<std::uint32_t>::max()) return IsoTpStartError::too_long;
  }
  tx_data_ = bytes;
  tx_pos_ = 0;
  tx_sn_ = 1;
  tx_waits_ = 0;
  tx_timer_restart_ = false;
  tx_error_ = IsoTpError::none;
  tx_state_ = IsoTpTxState::sending;
  tx_step_ = bytes.size() <= single_frame_capacity(config_.tx_dl) ? TxStep::single : TxStep::first;
  return IsoTpStartError::ok;
}

void IsoTpLink::cancel_send() noexcept {
  if (!sending()) return;
  tx_step_ = TxStep::idle;
  tx_state_ = IsoTpTxState::failed;
  tx_error_ = IsoTpError::none;
  ++counters_.tx_failed;
}

void IsoTpLink::fail_tx(IsoTpError e) noexcept {
  tx_step_ = TxStep::idle;
  tx_state_ = IsoTpTxState::failed;
  tx_error_ = e;
  ++counters_.tx_failed;
}

bool IsoTpLink::poll(hal::Micros now_us, hal::CanFrame& out) noexcept {
  // The receiver's FC first: the peer's sender is waiting for it.
  if (poll_receiver(now_us, out)) {
    last_out_ = LastOut::receiver;
    return true;
  }
  const bool sent = poll_sender(now_us, out);
  last_out_ = sent ? LastOut::sender : LastOut::none;
  return sent;
}

void IsoTpLink::confirm_sent(hal::Micros now_us) noexcept {
  // Each timer the frame started was set to poll's time; only move it later. A timer
  // that a received frame restarted since (tx_/rx_timer_restart_) starts anew anyway.
  switch (last_out_) {
    case LastOut::sender:
      if (now_us > tx_since_us_) tx_since_us_ = now_us;
      break;
    case LastOut::receiver:
      if (now_us > rx_since_us_) rx_since_us_ = now_us;
      break;
    case LastOut::none:
      break;
  }
  last_out_ = LastOut::none;
}

bool IsoTpLink::poll_sender(hal::Micros now_us, hal::CanFrame& out) noexcept {
  if (tx_timer_restart_) {
    tx_since_us_ = now_us;
    tx_timer_restart_ = false;
  }
  const std::size_t size = tx_data_.size();
  switch (tx_step_) {
    case TxStep::idle:
      return false;
    case TxStep::single: {
      out = new_frame();
      const auto n = static_cast<std::uint8_t>(size);
      std::uint8_t pci = 1;
      if (size <= 7) {
        out.data[0] = static_cast<std::uint8_t>(kPciSingle | n);
      } else {  // the FD escape: SF_DL in byte 1
        out.data[0] = kPciSingle;
        out.data[1] = n;
        pci = 2;
      }
      std::memcpy(&out.data[pci], tx_data_.data(), size);
      finish_frame(out, static_cast<std::uint8_t>(pci + n));
      tx_pos_ = size;
      tx_step_ = TxStep::idle;
      tx_state_ = IsoTpTxState::done;
      ++counters_.sent;
      return true;
    }
    case TxStep::first: {
      out = new_frame();
      const auto length = static_cast<std::uint32_t>(size);
      const std::uint8_t pci = first_frame_pci_bytes(length);
      if (pci == 2) {
        out.data[0] = static_cast<std::uint8_t>(kPciFirst | (length >> 8));
        out.data[1] = static_cast<std::uint8_t>(length);
      } else {
        out.data[0] = kPciFirst;
        out.data[1] = 0;
        for (std::size_t i = 0; i < 4; ++i) out.data[2 + i] = static_cast<std::uint8_t>(length >> (24 - 8 * i));
      }
      const std::size_t n = config_.tx_dl - pci;  // an FF is full: FF_DL exceeds an SF's room
      std::memcpy(&out.data[pci], tx_data_.data(), n);
      finish_frame(out, config_.tx_dl);
      tx_pos_ = n;
      tx_sn_ = 1;
      tx_step_ = TxStep::await_fc;
      tx_since_us_ = now_us;
      return true;
    }
    case TxStep::await_fc:
      if (elapsed_us(now_us, tx_since_us_) >= config_.n_bs_us) fail_tx(IsoTpError::timeout_bs);
      return false;
    case TxStep::consecutive: {
      if (!tx_cf_immediate_ && elapsed_us(now_us, tx_since_us_) < tx_gap_us_) return false;
      out = new_frame();
      out.data[0] = static_cast<std::uint8_t>(kPciConsecutive | tx_sn_);
      const std::size_t n = std::min<std::size_t>(size - tx_pos_, config_.tx_dl - 1U);
      std::memcpy(&out.data[1], tx_data_.data() + tx_pos_, n);
      finish_frame(out, static_cast<std::uint8_t>(1 + n));
      tx_pos_ += n;
      tx_sn_ = static_cast<std::uint8_t>((tx_sn_ + 1) & 0x0F);
      tx_cf_immediate_ = false;
      tx_since_us_ = now_us;
      if (tx_pos_ == size) {
        tx_step_ = TxStep::idle;
        tx_state_ = IsoTpTxState::done;
        ++counters_.sent;
      } else if (tx_bs_ != 0 && --tx_block_left_ == 0) {
        tx_step_ = TxStep::await_fc;  // N_Bs from this CF
      }
      return true;
    }
  }
  return false;
}

bool IsoTpLink::poll_receiver(hal::Micros now_us, hal::CanFrame& out) noexcept {
  if (rx_timer_restart_) {
    rx_since_us_ = now_us;
    rx_timer_restart_ = false;
  }
  if (rx_awaiting_ready_ && fc_due_ == FcDue::none) {
    if (receiver_ready()) {
      rx_awaiting_ready_ = false;
      if (pending_first_valid_) {
        pending_first_valid_ = false;
        accept_first(pending_first_);
      } else {
        fc_due_ = FcDue::cts;
      }
    } else if (elapsed_us(now_us, rx_since_us_) >= config_.wait_period_us) {
      if (rx_waits_ >= config_.max_wait_frames) {
        fail_rx(IsoTpError::wait_limit);  // the sender ends on its N_Bs
      } else {
        fc_due_ = FcDue::wait;
      }
    }
  }
  if (fc_due_ != FcDue::none) {
    out = new_frame();
    FlowControlPayload fc;
    switch (fc_due_) {
      case FcDue::cts:
        fc.pci = kPciFlowControl | static_cast<std::uint8_t>(FlowStatus::continue_to_send);
        fc.block_size = config_.block_size;
        fc.st_min = config_.st_min;
        rx_block_left_ = config_.block_size;
        rx_awaiting_cf_ = true;
        rx_waits_ = 0;
        break;
      case FcDue::wait:
        fc.pci = kPciFlowControl | static_cast<std::uint8_t>(FlowStatus::wait);
        ++rx_waits_;
        ++counters_.wait_sent;
        break;
      case FcDue::overflow:
      case FcDue::none:
        fc.pci = kPciFlowControl | static_cast<std::uint8_t>(FlowStatus::overflow);
        break;
    }
    wire::Writer w(std::span<std::uint8_t>(out.data.data(), kFlowControlBytes));
    w(fc);
    finish_frame(out, kFlowControlBytes);
    fc_due_ = FcDue::none;
    rx_since_us_ = now_us;  // N_Cr, or the next WAIT, from this FC
    return true;
  }
  if (rx_awaiting_cf_ && elapsed_us(now_us, rx_since_us_) >= config_.n_cr_us) fail_rx(IsoTpError::timeout_cr);
  return false;
}

hal::Micros IsoTpLink::next_due_us() const noexcept {
  // A timer that restarts on the next poll, or a frame owed, make that poll the next event.
  if (tx_timer_restart_ || rx_timer_restart_ || fc_due_ != FcDue::none) return 0;
  hal::Micros due = kNothingDue;
  switch (tx_step_) {
    case TxStep::idle: break;
    case TxStep::single:
    case TxStep::first: return 0;
    case TxStep::await_fc: due = tx_since_us_ + config_.n_bs_us; break;
    case TxStep::consecutive:
      if (tx_cf_immediate_) return 0;
      due = tx_since_us_ + tx_gap_us_;
      break;
  }
  if (rx_awaiting_ready_) due = std::min(due, rx_since_us_ + (receiver_ready() ? 0 : config_.wait_period_us));
  if (rx_awaiting_cf_) due = std::min(due, rx_since_us_ + config_.n_cr_us);
  return due;
}

// ---- Frames in ----

void IsoTpLink::on_frame(const hal::CanFrame& f) noexcept {
  if (f.id != config_.rx_id || f.extended != config_.extended_ids) return;
  if ((f.fd && !config_.fd) || f.length == 0 || !hal::is_valid(f)) {
    ++counters_.ignored;
    return;
  }
  switch (pci_type(f.data[0])) {
    case PciType::single: on_single(f); return;
    case PciType::first: on_first(f); return;
    case PciType::consecutive: on_consecutive(f); return;
    case PciType::flow_control: on_flow_control(f); return;
  }
  ++counters_.ignored;  // PCI types 4..15 are reserved
}

void IsoTpLink::fail_rx(IsoTpError e) noexcept {
  rx_error_ = e;
  ++counters_.rx_failed;
  if (rx_state_ == IsoTpRxState::receiving) rx_state_ = IsoTpRxState::idle;
  rx_awaiting_cf_ = false;
  rx_awaiting_ready_ = false;
  pending_first_valid_ = false;
  fc_due_ = FcDue::none;
}

void IsoTpLink::on_single(const hal::CanFrame& f) noexcept {
  std::uint32_t length = 0;
  std::uint8_t pci = 1;
  if (f.length <= kClassicDl) {
    length = low_nibble(f.data[0]);
  } else if (low_nibble(f.data[0]) == 0) {  // FD escape
    length = f.data[1];
    pci = 2;
  }
  if (length == 0 || length > std::uint32_t{f.length} - pci) {
    ++counters_.ignored;
    return;
  }
  if (rx_state_ == IsoTpRxState::complete) {
    fail_rx(IsoTpError::message_dropped);  // the held message stays
    return;
  }
  if (rx_state_ == IsoTpRxState::receiving || pending_first_valid_) fail_rx(IsoTpError::unexpected_frame);
  if (length > rx_buffer_.size()) {
    fail_rx(IsoTpError::too_large);
    return;
  }
  std::memcpy(rx_buffer_.data(), &f.data[pci], length);
  rx_length_ = length;
  rx_pos_ = length;
  rx_state_ = IsoTpRxState::complete;
  ++counters_.received;
}

void IsoTpLink::on_first(const hal::CanFrame& f) noexcept {
  const std::uint8_t dl = f.length;
  const bool full = f.fd ? dl >= kClassicDl : dl == kClassicDl;
  const FirstFrameHeader h = full ? parse_first(f, dl) : FirstFrameHeader{};
  if (!h.valid) {
    ++counters_.ignored;
    return;
  }
  if (rx_state_ == IsoTpRxState::receiving || pending_first_valid_) fail_rx(IsoTpError::unexpected_frame);
  if (h.length > rx_buffer_.size()) {
    fail_rx(IsoTpError::too_large);
    fc_due_ = FcDue::overflow;
    return;
  }
  if (rx_state_ == IsoTpRxState::complete) {  // the buffer is taken: hold the FF, answer WAIT
    pending_first_ = f;
    pending_first_valid_ = true;
    owe_flow_control();
    return;
  }
  accept_first(f);
}

void IsoTpLink::accept_first(const hal::CanFrame& f) noexcept {
  const FirstFrameHeader h = parse_first(f, f.length);
  rx_dl_ = f.length;
  rx_length_ = h.length;
  const std::size_t n = rx_dl_ - h.pci_bytes;
  std::memcpy(rx_buffer_.data(), &f.data[h.pci_bytes], n);
  rx_pos_ = n;
  rx_sn_ = 1;
  rx_waits_ = 0;
  rx_state_ = IsoTpRxState::receiving;
  owe_flow_control();
}

void IsoTpLink::owe_flow_control() noexcept {
  rx_awaiting_cf_ = false;
  if (receiver_ready()) {
    fc_due_ = FcDue::cts;
  } else if (config_.max_wait_frames == 0) {
    fail_rx(IsoTpError::wait_limit);
  } else {
    rx_awaiting_ready_ = true;
    fc_due_ = FcDue::wait;
  }
}

void IsoTpLink::on_consecutive(const hal::CanFrame& f) noexcept {
  if (rx_state_ != IsoTpRxState::receiving || !rx_awaiting_cf_ || f.length > rx_dl_) {
    ++counters_.ignored;
    return;
  }
  const std::size_t n = std::min<std::size_t>(rx_length_ - rx_pos_, rx_dl_ - 1U);
  if (std::size_t{f.length} - 1U < n) {  // shorter than its share: only the last CF may be short
    ++counters_.ignored;
    return;
  }
  if (low_nibble(f.data[0]) != rx_sn_) {
    fail_rx(IsoTpError::wrong_sequence);
    return;
  }
  std::memcpy(rx_buffer_.data() + rx_pos_, &f.data[1], n);
  rx_pos_ += n;
  rx_sn_ = static_cast<std::uint8_t>((rx_sn_ + 1) & 0x0F);
  rx_timer_restart_ = true;
  if (rx_pos_ == rx_length_) {
    rx_awaiting_cf_ = false;
    rx_state_ = IsoTpRxState::complete;
    ++counters_.received;
  } else if (config_.block_size != 0 && --rx_block_left_ == 0) {
    owe_flow_control();
  }
}

void IsoTpLink::on_flow_control(const hal::CanFrame& f) noexcept {
  if (tx_step_ != TxStep::await_fc || f.length < kFlowControlBytes) {
    ++counters_.ignored;
    return;
  }
  FlowControlPayload fc;
  wire::Reader r(std::span<const std::uint8_t>(f.data.data(), kFlowControlBytes));
  r(fc);
  switch (low_nibble(fc.pci)) {
    case static_cast<std::uint8_t>(FlowStatus::continue_to_send):
      tx_bs_ = fc.block_size;
      tx_block_left_ = fc.block_size;
      tx_gap_us_ = std::max(st_min_us(fc.st_min), config_.min_cf_gap_us);
      tx_waits_ = 0;
      tx_cf_immediate_ = true;
      tx_step_ = TxStep::consecutive;
      return;
    case static_cast<std::uint8_t>(FlowStatus::wait):
      ++counters_.wait_received;
      if (++tx_waits_ > config_.max_wait_frames) {
        fail_tx(IsoTpError::wait_limit);
      } else {
        tx_timer_restart_ = true;  // N_Bs again
      }
      return;
    case static_cast<std::uint8_t>(FlowStatus::overflow):
      fail_tx(IsoTpError::overflow);
      return;
    default:
      fail_tx(IsoTpError::invalid_flow_status);
      return;
  }
}

std::span<const std::uint8_t> IsoTpLink::message() const noexcept {
  if (rx_state_ != IsoTpRxState::complete) return {};
  return std::span<const std::uint8_t>(rx_buffer_.data(), rx_length_);
}

void IsoTpLink::release_message() noexcept {
  if (rx_state_ == IsoTpRxState::complete) rx_state_ = IsoTpRxState::idle;
}

}  // namespace pvg::can
