#include "pvg/app/update_session.hpp"

#include <algorithm>

#include "pvg/can/ids.hpp"
#include "pvg/check.hpp"

namespace pvg::app {
namespace {

using can::UpdateCode;
using can::UpdateKind;
using can::UpdateState;

can::IsoTpConfig link_config(const UpdateConfig& c) noexcept {
  can::IsoTpConfig l;
  l.tx_id = can::id::kIsoTpAppToHost;
  l.rx_id = can::id::kIsoTpHostToApp;
  l.fd = c.profile == can::BusProfile::fd;
  l.tx_dl = l.fd ? std::uint8_t{64} : can::isotp::kClassicDl;
  l.bit_rate_switch = l.fd;  // as every FD frame of pvg (profile.hpp)
  l.block_size = c.block_size;
  l.st_min = can::isotp::st_min_raw(c.st_min_us);
  l.n_cr_us = c.n_cr_us;
  return l;
}

// The slots' refusal of an update as the host link's result.
UpdateCode code_of(image::UpdateStatus s) noexcept {
  switch (s) {
    case image::UpdateStatus::ok: return UpdateCode::ok;
    case image::UpdateStatus::bad_layout:
    case image::UpdateStatus::not_booted: return UpdateCode::unavailable;
    case image::UpdateStatus::busy: return UpdateCode::busy;
    case image::UpdateStatus::bad_size: return UpdateCode::bad_size;
    case image::UpdateStatus::invalid_image: return UpdateCode::invalid_image;
    case image::UpdateStatus::not_newer: return UpdateCode::not_newer;
    case image::UpdateStatus::trial_pending: return UpdateCode::trial_pending;
    case image::UpdateStatus::flash_error: return UpdateCode::flash_error;
    case image::UpdateStatus::commit_failed: return UpdateCode::commit_failed;
    case image::UpdateStatus::no_update:
    case image::UpdateStatus::overrun:
    case image::UpdateStatus::incomplete: break;
  }
  return UpdateCode::no_session;
}

}  // namespace

UpdateSession::UpdateSession(hal::Flash& flash, UpdateStore& store, const UpdateConfig& config) noexcept
    : flash_(&flash), store_(&store), config_(config), link_(link_config(config)) {
  PVG_DCHECK(is_valid(config));
}

bool UpdateSession::on_frame(const hal::CanFrame& f) noexcept {
  if (f.extended || f.id != can::id::kIsoTpHostToApp) return false;
  link_.on_frame(f);
  return true;
}

void UpdateSession::poll(hal::Micros now, BusPort& port) noexcept {
  if (state_ != UpdateState::idle && state_ != UpdateState::receiving) last_request_us_ = now;  // the app is busy, not the host
  if (op_pending_) {
    finish_flash_operation(now);
  } else {
    switch (state_) {
      case UpdateState::erasing: step_erase(now); break;
      case UpdateState::programming: step_program(now); break;
      case UpdateState::verifying:
        if (!request_held_ && link_.rx_state() == can::IsoTpRxState::complete) {
          verify_request();
        } else {
          step_verify(now);
        }
        break;
      case UpdateState::committing: break;  // the record's program is pending (op_pending_)
      case UpdateState::idle:
      case UpdateState::receiving:
        if (!request_held_ && link_.rx_state() == can::IsoTpRxState::complete) {
          on_request(now);
        } else if (state_ == UpdateState::receiving && now - last_request_us_ > config_.idle_timeout_us) {
          state_ = UpdateState::idle;  // the uploader is gone: nobody to answer
          last_end_ = UpdateCode::timed_out;
        }
        break;
    }
  }
  send_frames(now, port);
}

bool UpdateSession::authentic(std::span<const std::uint8_t>& m, UpdateKind& kind) noexcept {
  kind = static_cast<UpdateKind>(m[0]);
  if (auth_ == nullptr) return true;
  const bool secured = (m[0] & can::kSecuredKind) != 0;
  kind = static_cast<UpdateKind>(m[0] & ~can::kSecuredKind);
  can::SecOcVerdict v = can::SecOcVerdict::ok;
  if (secured) {
    v = auth_->check_update_request(m, m);
  } else if (can::needs_mac(kind)) {
    v = auth_->refuse_unauthenticated();
  }
  if (v == can::SecOcVerdict::ok) return true;
  reply(kind, UpdateCode::not_authentic, static_cast<std::uint8_t>(v));
  return false;
}

void UpdateSession::on_request(hal::Micros now) noexcept {
  request_held_ = true;
  std::span<const std::uint8_t> m = link_.message();
  UpdateKind kind{};
  if (!authentic(m, kind)) return;  // only authentic, fresh requests change anything (not even the idle timer)
  last_request_us_ = now;
  const bool open = state_ != UpdateState::idle;
  switch (kind) {
    case UpdateKind::begin:
      if (open) return reply(kind, UpdateCode::busy);  // a second uploader: the open session goes on
      return begin(m);
    case UpdateKind::data:
      if (!open) return reply(kind, UpdateCode::no_session);
      return data(m);
    case UpdateKind::commit:
      if (!open) return reply(kind, UpdateCode::no_session);
      if (m.size() != 1) return reply(kind, UpdateCode::bad_request);
      return commit();
    case UpdateKind::abort:
      if (!open) return reply(kind, UpdateCode::no_session);
      if (m.size() != 1) return reply(kind, UpdateCode::bad_request);
      return end(kind, UpdateCode::ok);
    case UpdateKind::status:
      if (m.size() != 1) return reply(kind, UpdateCode::bad_request);
      return reply(kind, last_end_, static_cast<std::uint8_t>(state_));
  }
  reply(static_cast<UpdateKind>(0), UpdateCode::bad_request);
}

void UpdateSession::begin(std::span<const std::uint8_t> m) noexcept {
  programmed_ = 0;  // no session is open: a refusal reports nothing programmed
  can::UpdateBegin b;
  if (m.size() != can::kUpdateBeginBytes || !wire::decode(m, b)) return reply(UpdateKind::begin, UpdateCode::bad_request);
  image::UpdateArea area;
  if (const image::UpdateResult r = store_->update_area(b.size, area); !r.ok()) {
    return reply(UpdateKind::begin, code_of(r.status));
  }
  if (!(b.sequence > store_->running_sequence())) return reply(UpdateKind::begin, UpdateCode::not_newer);
  model_ = store_->model_storage();
  if (model_ == nullptr) return reply(UpdateKind::begin, code_of(image::UpdateStatus::bad_layout));
  committed_ = false;  // this begin erases the slot a commit before wrote
  area_ = area;
  size_ = b.size;
  sequence_ = b.sequence;
  sha256_ = b.sha256;
  hash_.reset();
  erased_ = 0;
  programmed_ = 0;
  last_end_ = UpdateCode::ok;
  state_ = UpdateState::erasing;
}

void UpdateSession::data(std::span<const std::uint8_t> m) noexcept {
  can::UpdateDataHeader h;
  if (m.size() <= can::kUpdateDataHeaderBytes || !wire::decode(m, h)) return reply(UpdateKind::data, UpdateCode::bad_request);
  const std::span<const std::uint8_t> bytes = m.subspan(can::kUpdateDataHeaderBytes);
  if (h.offset != programmed_) return reply(UpdateKind::data, UpdateCode::out_of_order);
  if (bytes.size() > size_ - programmed_) return end(UpdateKind::data, UpdateCode::overrun);
  const bool last = bytes.size() == size_ - programmed_;
  if (!last && bytes.size() % can::kUpdateDataAlignBytes != 0) return reply(UpdateKind::data, UpdateCode::misaligned);
  piece_ = bytes;
  piece_done_ = 0;
  state_ = UpdateState::programming;
}

void UpdateSession::commit() noexcept {
  if (programmed_ != size_) return reply(UpdateKind::commit, UpdateCode::incomplete);
  sealed_ = false;
  job_running_ = false;
  verify_steps_ = 0;
  state_ = UpdateState::verifying;
  // Its reply comes when the verify ends; the link takes the next request meanwhile (an
  // abort during the verify is acted on: verify_request).
  link_.release_message();
  request_held_ = false;
}

// The commit record's sector first, then the others in order.
void UpdateSession::step_erase(hal::Micros now) noexcept {
  if (erased_ == area_.sector_count) {
    state_ = UpdateState::receiving;
    return reply(UpdateKind::begin, UpdateCode::ok);
  }
  const std::uint32_t last = area_.first_sector + area_.sector_count - 1;
  const std::uint32_t sector = erased_ == 0 ? last : area_.first_sector + erased_ - 1;
  if (const hal::FlashStatus s = flash_->start_erase(sector, now); s != hal::FlashStatus::ok) {
    if (s == hal::FlashStatus::busy) return;  // another user of the flash: try again next poll
    return end(UpdateKind::begin, UpdateCode::flash_error, static_cast<std::uint8_t>(s));
  }
  op_pending_ = true;
}

void UpdateSession::step_program(hal::Micros now) noexcept {
  const auto left = static_cast<std::uint32_t>(piece_.size()) - piece_done_;
  if (left == 0) {
    state_ = UpdateState::receiving;
    return reply(UpdateKind::data, UpdateCode::ok);
  }
  const std::uint32_t unit = flash_->geometry().program_unit_bytes;
  std::uint32_t take = std::min(left, config_.program_chunk_bytes);
  std::span<const std::uint8_t> bytes = piece_.subspan(piece_done_, take);
  std::span<const std::uint8_t> program = bytes;
  if (take % unit != 0) {  // the image's last bytes: one padded unit (programming erased bytes changes nothing)
    if (take > unit) {
      take = take / unit * unit;
      bytes = bytes.first(take);
      program = bytes;
    } else {
      std::fill(tail_.begin(), tail_.end(), flash_->geometry().erased_value);
      std::copy(bytes.begin(), bytes.end(), tail_.begin());
      program = std::span<const std::uint8_t>(tail_.data(), unit);
    }
  }
  const hal::FlashStatus s = flash_->start_program(area_.base + programmed_, program, now);
  if (s == hal::FlashStatus::busy) return;
  if (s != hal::FlashStatus::ok) return end(UpdateKind::data, UpdateCode::flash_error, static_cast<std::uint8_t>(s));
  hash_.update(bytes);
  piece_done_ += take;
  programmed_ += take;
  op_pending_ = true;
}

// A request that arrives while commit verifies (the uploader waits for commit's reply, so
// this is an abort, a status query or a second uploader): abort ends the session before
// anything is committed; nothing else may change the session now.
void UpdateSession::verify_request() noexcept {
  request_held_ = true;
  std::span<const std::uint8_t> m = link_.message();
  UpdateKind kind{};
  if (!authentic(m, kind)) return;
  if (kind == UpdateKind::abort && m.size() == 1) {
    job_running_ = false;
    return end(kind, UpdateCode::ok);
  }
  if (kind == UpdateKind::status && m.size() == 1) return reply(kind, last_end_, static_cast<std::uint8_t>(state_));
  reply(kind, UpdateCode::busy);
}

// One step per poll: the received bytes' SHA-256 against begin's and the job set up; one
// validator step per poll until its verdict; the verdict judged; the record programmed.
void UpdateSession::step_verify(hal::Micros now) noexcept {
  if (!sealed_) {
    if (!job_running_) {
      if (hash_.finish() != sha256_) return end(UpdateKind::commit, UpdateCode::sha_mismatch);
      const image::UpdateResult r = store_->start_seal(area_, size_, job_, *model_);
      if (!r.ok()) return end(UpdateKind::commit, code_of(r.status), static_cast<std::uint8_t>(r.flash));
      job_running_ = true;
      return;
    }
    if (!job_.done()) {
      (void)job_.step();
      ++verify_steps_;
      return;
    }
    return judge_sealed();
  }
  const hal::FlashStatus s = flash_->start_program(area_.commit_address, record_, now);
  if (s == hal::FlashStatus::busy) return;  // another user of the flash: again at the next poll
  if (s != hal::FlashStatus::ok) return end(UpdateKind::commit, UpdateCode::flash_error, static_cast<std::uint8_t>(s));
  state_ = UpdateState::committing;
  op_pending_ = true;
}

void UpdateSession::judge_sealed() noexcept {
  job_running_ = false;
  std::uint32_t sequence = 0;
  const image::UpdateResult r = store_->finish_seal(job_, record_, sequence);
  if (r.status == image::UpdateStatus::invalid_image) {
    return end(UpdateKind::commit, UpdateCode::invalid_image, static_cast<std::uint8_t>(r.image.reason));
  }
  if (r.ok() && sequence != sequence_) return end(UpdateKind::commit, UpdateCode::sequence_mismatch);
  if (!r.ok()) return end(UpdateKind::commit, code_of(r.status), static_cast<std::uint8_t>(r.flash));
  if (board_rule_ != nullptr) {  // what the app's boot would refuse on this board
    const image::Reason board = board_rule_(board_context_, facts_of(*model_));
    if (board != image::Reason::ok) return end(UpdateKind::commit, UpdateCode::invalid_image, static_cast<std::uint8_t>(board));
  }
  sealed_ = true;
}

void UpdateSession::step_commit_done() noexcept {
  std::array<std::uint8_t, image::kCommitRecordBytes> back{};
  if (const hal::FlashStatus s = flash_->read(area_.commit_address, back); s != hal::FlashStatus::ok) {
    return end(UpdateKind::commit, UpdateCode::flash_error, static_cast<std::uint8_t>(s));
  }
  if (back != record_) return end(UpdateKind::commit, UpdateCode::commit_failed);
  ++commits_;
  committed_ = true;  // *model_ holds its model until the next begin or boot
  committed_loads_ = store_->storage_loads();
  end(UpdateKind::commit, UpdateCode::ok);
}

void UpdateSession::finish_flash_operation(hal::Micros now) noexcept {
  const hal::FlashStatus s = flash_->poll_operation(now);
  if (s == hal::FlashStatus::busy) return;
  op_pending_ = false;
  const UpdateKind kind = state_ == UpdateState::erasing       ? UpdateKind::begin
                          : state_ == UpdateState::programming ? UpdateKind::data
                                                               : UpdateKind::commit;
  if (s != hal::FlashStatus::ok) return end(kind, UpdateCode::flash_error, static_cast<std::uint8_t>(s));
  if (state_ == UpdateState::erasing) ++erased_;
  if (state_ == UpdateState::committing) step_commit_done();
}

void UpdateSession::reply(UpdateKind kind, UpdateCode code, std::uint8_t detail) noexcept {
  const can::UpdateReply r{static_cast<std::uint8_t>(kind), static_cast<std::uint8_t>(code), detail, programmed_};
  (void)wire::encode(r, std::span<std::uint8_t>(reply_));
  if (link_.sending()) link_.cancel_send();  // the uploader waits for one reply at a time: a newer one wins
  (void)link_.start_send(reply_);
  if (request_held_) {
    link_.release_message();
    request_held_ = false;
  }
}

void UpdateSession::end(UpdateKind kind, UpdateCode code, std::uint8_t detail) noexcept {
  state_ = UpdateState::idle;
  last_end_ = code;
  reply(kind, code, detail);
}

void UpdateSession::send_frames(hal::Micros now, BusPort& port) noexcept {
  for (int k = 0; k < kMaxFramesPerPoll; ++k) {
    if (!frame_held_) {
      if (!link_.poll(now, held_frame_)) return;
      frame_held_ = true;
    }
    if (!port.send(held_frame_)) return;  // the queue is full: again at the next poll
    frame_held_ = false;
  }
}

}  // namespace pvg::app
