#include "pvg/host/image_uploader.hpp"

#include <algorithm>
#include <stdexcept>

#include "pvg/app/command_auth.hpp"
#include "pvg/can/ids.hpp"
#include "pvg/can/secured_messages.hpp"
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
  } else if (code == can::UpdateCode::not_authentic) {
    s += ", " + std::string(can::to_string(static_cast<can::SecOcVerdict>(r.detail)));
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
  if (options_.mac_key) options_.piece_bytes = std::min(options_.piece_bytes, can::kUpdateMaxSecuredDataBytes);
  message_.resize(can::kUpdateMaxRequestBytes);
}

void ImageUploader::send_freshness_read() {
  const can::HostCommand c{options_.host_sequence++, can::HostCommandKind::read_freshness,
                           static_cast<std::uint8_t>(can::SecuredLink::update)};
  (void)port_->send(can::encode_host_command(options_.profile, c));  // lost: sent again in 100 ms
  sync_sent_us_ = now_us_;
}

void ImageUploader::on_host_frame(const hal::CanFrame& f) {
  can::HostFreshness v;
  if (phase_ != Phase::sync || can::decode_host_freshness(f, options_.profile, v) != can::HostDecode::ok ||
      v.link != can::SecuredLink::update) {
    return;
  }
  freshness_ = v.last_accepted + 1;
  send_begin();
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
  begin_ = b;
  standalone_ = false;
  acked_ = 0;
  next_offset_ = 0;
  error_.clear();
  stamp_at_poll_ = true;  // called between polls: its time is the next poll's, not the last one's
  if (options_.mac_key) {
    phase_ = Phase::sync;
    sync_started_us_ = now_us_;
    return send_freshness_read();
  }
  send_begin();
}

void ImageUploader::send_begin() {
  phase_ = Phase::begin;
  send_message(can::UpdateKind::begin, can::encode_update_begin(begin_, message_));
}

void ImageUploader::send_request(can::UpdateKind kind) {
  standalone_ = true;
  error_.clear();
  phase_ = kind == can::UpdateKind::begin ? Phase::begin : Phase::commit;
  send_message(kind, can::encode_update_simple(kind, message_));
  stamp_at_poll_ = true;
}

void ImageUploader::send_message(can::UpdateKind kind, std::size_t length) {
  if (length == 0) return fail("request did not encode");
  if (options_.mac_key && can::needs_mac(kind)) {  // kind | secured bit, then [freshness][MAC]
    message_[0] = static_cast<std::uint8_t>(message_[0] | can::kSecuredKind);
    can::SecuredTrailer t;
    t.freshness = freshness_++;
    t.mac = app::secoc_mac(*options_.mac_key, can::id::kIsoTpHostToApp,
                           std::span<const std::uint8_t>(message_.data(), length), t.freshness);
    if (length + can::kSecuredTrailerBytes > message_.size() ||
        !wire::encode(t, std::span<std::uint8_t>(message_).subspan(length, can::kSecuredTrailerBytes))) {
      return fail("authenticated request did not encode");
    }
    length += can::kSecuredTrailerBytes;
  }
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
  if (stamp_at_poll_) {
    sent_at_us_ = now_us;
    sync_started_us_ = now_us;
    stamp_at_poll_ = false;
  }
  hal::CanFrame f;
  while (port_->receive(f)) {
    if (f.id == can::id::kHostFreshness) {
      on_host_frame(f);
    } else {
      link_.on_frame(f);
    }
  }
  if (phase_ == Phase::sync) {
    if (now_us - sync_started_us_ > options_.reply_timeout_us) {
      return fail("no answer from the app to read_freshness within " + std::to_string(options_.reply_timeout_us / 1000) +
                  " ms (is a MAC key provisioned on the board?)");
    }
    if (now_us - sync_sent_us_ > 100'000) send_freshness_read();
  }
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
    link_.confirm_sent(now_us);  // a frame held from an earlier poll left only now
    held_.reset();
  }
}

}  // namespace pvg::host
