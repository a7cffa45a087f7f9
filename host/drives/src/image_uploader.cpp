#include "pvg/host/image_uploader.hpp"

#include <algorithm>
#include <stdexcept>

#include "pvg/can/ids.hpp"
#include "pvg/crypto/sha256.hpp"
#include "pvg/hal/flash.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/reason.hpp"

namespace pvg::host {
namespace {

can::IsoTpConfig link_config(const UploadOptions& o) {
  can::IsoTpConfig c;
  c.tx_id = can::id::kIsoTpHostToApp;
  c.rx_id = can::id::kIsoTpAppToHost;
  c.fd = o.profile == can::BusProfile::fd;
  c.tx_dl = c.fd ? std::uint8_t{64} : can::isotp::kClassicDl;
  c.bit_rate_switch = c.fd;
  c.min_cf_gap_us = o.min_cf_gap_us;
  return c;
}

const char* kind_name(std::uint8_t k) {
  switch (static_cast<can::UpdateKind>(k)) {
    case can::UpdateKind::begin: return "begin";
    case can::UpdateKind::data: return "data";
    case can::UpdateKind::commit: return "commit";
    case can::UpdateKind::abort: return "abort";
    case can::UpdateKind::status: return "status";
  }
  return "unknown request";
}

}  // namespace

std::string describe_reply(const can::UpdateReply& r) {
  const auto code = static_cast<can::UpdateCode>(r.result);
  std::string s = std::string(kind_name(r.kind)) + ": " + can::to_string(code) + " (result " + std::to_string(r.result);
  if (code == can::UpdateCode::invalid_image) {
    s += ", image reason " + std::to_string(r.detail) + ": " + image::to_string(static_cast<image::Reason>(r.detail));
  } else if (code == can::UpdateCode::flash_error) {
    s += ", flash: " + std::string(hal::to_string(static_cast<hal::FlashStatus>(r.detail)));
  }
  return s + ")";
}

ImageUploader::ImageUploader(hal::Can& port, const UploadOptions& options)
    : port_(&port), options_(options), link_(link_config(options)) {
  if (options_.piece_bytes == 0 || options_.piece_bytes > can::kUpdateMaxDataBytes ||
      options_.piece_bytes % can::kUpdateDataAlignBytes != 0) {
    throw std::invalid_argument("upload piece size must be a multiple of 64 bytes up to 1024");
  }
  message_.resize(can::kUpdateMaxRequestBytes);
}

void ImageUploader::start(std::span<const std::uint8_t> image) {
  image_.assign(image.begin(), image.end());
  image::Header h;
  if (image_.size() < image::kHeaderBytes || !wire::decode(std::span<const std::uint8_t>(image_), h)) {
    return fail("the file is shorter than an image header");
  }
  can::UpdateBegin b;
  b.size = static_cast<std::uint32_t>(image_.size());
  b.sequence = h.sequence;
  crypto::Sha256 sha;
  sha.update(image_);
  b.sha256 = sha.finish();
  standalone_ = false;
  acked_ = 0;
  next_offset_ = 0;
  error_.clear();
  phase_ = Phase::begin;
  send_message(can::UpdateKind::begin, can::encode_update_begin(b, message_));
}

void ImageUploader::send_request(can::UpdateKind kind) {
  standalone_ = true;
  error_.clear();
  phase_ = kind == can::UpdateKind::begin ? Phase::begin : Phase::commit;
  send_message(kind, can::encode_update_simple(kind, message_));
}

void ImageUploader::send_message(can::UpdateKind kind, std::size_t length) {
  if (length == 0) return fail("request did not encode");
  if (link_.start_send(std::span<const std::uint8_t>(message_.data(), length)) != can::IsoTpStartError::ok) {
    return fail("the ISO-TP link refused the request");
  }
  awaiting_ = kind;
  waiting_ = true;
  sent_at_us_ = now_us_;
}

void ImageUploader::send_next() {
  if (next_offset_ < image_.size()) {
    phase_ = Phase::data;
    const std::size_t n = std::min(options_.piece_bytes, image_.size() - next_offset_);
    const std::size_t len = can::encode_update_data(static_cast<std::uint32_t>(next_offset_),
                                                    std::span<const std::uint8_t>(image_).subspan(next_offset_, n), message_);
    if (corrupt_at_ && *corrupt_at_ >= next_offset_ && *corrupt_at_ < next_offset_ + n) {
      message_[can::kUpdateDataHeaderBytes + (*corrupt_at_ - next_offset_)] ^= 0x01;  // one bit flipped on the way
      corrupt_at_.reset();
    }
    next_offset_ += n;
    return send_message(can::UpdateKind::data, len);
  }
  phase_ = Phase::commit;
  send_message(can::UpdateKind::commit, can::encode_update_simple(can::UpdateKind::commit, message_));
}

void ImageUploader::on_reply(const can::UpdateReply& r) {
  last_reply_ = r;
  if (r.kind != static_cast<std::uint8_t>(awaiting_)) return;  // a stale reply: not the one awaited
  waiting_ = false;
  const auto code = static_cast<can::UpdateCode>(r.result);
  if (code == can::UpdateCode::ok) acked_ = r.received;
  if (standalone_) {
    phase_ = Phase::done;
    return;
  }
  if (awaiting_ == can::UpdateKind::abort) return fail("aborted: the app ended the session (" + describe_reply(r) + ")");
  if (code != can::UpdateCode::ok) return fail("the app refused " + describe_reply(r));
  if (abort_requested_) {
    return send_message(can::UpdateKind::abort, can::encode_update_simple(can::UpdateKind::abort, message_));
  }
  if (awaiting_ == can::UpdateKind::commit) {
    phase_ = Phase::done;
    return;
  }
  send_next();
}

void ImageUploader::fail(const std::string& why) {
  phase_ = Phase::failed;
  waiting_ = false;
  error_ = why;
}

void ImageUploader::poll(std::uint64_t now_us) {
  now_us_ = now_us;
  hal::CanFrame f;
  while (port_->receive(f)) link_.on_frame(f);
  if (link_.rx_state() == can::IsoTpRxState::complete) {
    can::UpdateReply r;
    const bool decoded = can::decode_update_reply(link_.message(), r);
    link_.release_message();
    if (decoded && waiting_) on_reply(r);
  }
  if (waiting_ && link_.tx_state() == can::IsoTpTxState::failed) {
    fail("ISO-TP send failed (error " + std::to_string(static_cast<int>(link_.tx_error())) +
         "): the app does not answer on 0x6A1");
  } else if (waiting_ && now_us - sent_at_us_ > options_.reply_timeout_us) {
    fail(std::string("no reply from the app to ") + kind_name(static_cast<std::uint8_t>(awaiting_)) + " within " +
         std::to_string(options_.reply_timeout_us / 1000) + " ms");
  }
  for (;;) {
    if (!held_) {
      hal::CanFrame out;
      if (!link_.poll(now_us, out)) break;
      held_ = out;
    }
    if (port_->send(*held_) != hal::SendResult::ok) break;  // queue full: again at the next poll
    held_.reset();
  }
}

}  // namespace pvg::host
