// The host's end of the image update over the bus: sends an image to the app's update
// session (pvg/app/update_session.hpp) as begin, data pieces and commit, one request at a
// time, each answered by the app (pvg/can/update_messages.hpp, the one wire format), over
// core's ISO-TP endpoint on 0x6A0/0x6A1. Polled on any hal::Can port: a simulated bus
// port in the tests, a SocketCAN socket in `pvg upload`.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pvg/can/isotp.hpp"
#include "pvg/can/profile.hpp"
#include "pvg/can/update_messages.hpp"
#include "pvg/hal/can.hpp"
#include "pvg/keys/key_area.hpp"

namespace pvg::host {

struct UploadOptions {
  can::BusProfile profile = can::BusProfile::fd;
  std::size_t piece_bytes = can::kUpdateMaxDataBytes;  // image bytes per data request (a multiple of 64)
  std::uint64_t reply_timeout_us = 10'000'000;         // per request: erase, program or validate, and the bus
  std::uint32_t min_cf_gap_us = 0;                     // the uploader's own floor between its frames [µs]
  // The board's MAC key (authenticated commands, pvg/app/command_auth.hpp): with it, the
  // uploader first reads the app's update freshness (host command read_freshness, plain,
  // with E2E sequence `host_sequence`, again every 100 ms until answered), then sends every
  // request but status authenticated, in pieces of at most kUpdateMaxSecuredDataBytes.
  std::optional<keys::MacKey> mac_key;
  std::uint8_t host_sequence = 0xA5;
};

class ImageUploader {
 public:
  enum class Phase : std::uint8_t { idle, sync, begin, data, commit, done, failed };

  ImageUploader(hal::Can& port, const UploadOptions& options);

  // Starts sending `image` (copied). Its sequence is read from its header; `sha256` and
  // `size` of begin are computed here. A request alone (status, abort): send_request().
  void start(std::span<const std::uint8_t> image);
  // One request on its own (status, abort, or a begin of `image` without the rest).
  void send_request(can::UpdateKind kind);
  // Receives what the port holds, sends what is due.
  void poll(std::uint64_t now_us);

  Phase phase() const { return phase_; }
  bool finished() const { return phase_ == Phase::done || phase_ == Phase::failed; }
  bool ok() const { return phase_ == Phase::done; }
  std::size_t acknowledged_bytes() const { return acked_; }  // image bytes the app programmed
  std::size_t total_bytes() const { return image_.size(); }
  // The app's last reply (none before the first).
  const std::optional<can::UpdateReply>& last_reply() const { return last_reply_; }
  // Why it failed: the app's reason (result code, and what the detail names), or the
  // transport's. Empty unless failed.
  const std::string& error() const { return error_; }
  // Ends the upload at the next request boundary with an abort (the app's slot stays
  // invalid); it fails then with "aborted".
  void request_abort() { abort_requested_ = true; }
  // For tests: damage the next data piece's byte `at` after it is hashed (a corrupted segment).
  void corrupt_byte_at(std::size_t at) { corrupt_at_ = at; }

 private:
  void send_next();
  void send_begin();
  void send_freshness_read();
  void on_host_frame(const hal::CanFrame& f);
  void send_message(can::UpdateKind kind, std::size_t length);
  void on_reply(const can::UpdateReply& r);
  void fail(const std::string& why);

  hal::Can* port_;
  UploadOptions options_;
  can::IsoTpEndpoint<64> link_;
  std::vector<std::uint8_t> image_;
  std::vector<std::uint8_t> message_;
  Phase phase_ = Phase::idle;
  bool standalone_ = false;  // a request of send_request: done at its reply
  can::UpdateKind awaiting_ = can::UpdateKind::status;
  bool waiting_ = false;
  std::uint64_t sent_at_us_ = 0;
  bool stamp_at_poll_ = false;  // a request sent outside poll(): its reply timeout starts at the next poll
  std::uint64_t now_us_ = 0;
  std::size_t acked_ = 0;
  std::size_t next_offset_ = 0;
  std::optional<std::size_t> corrupt_at_;
  bool abort_requested_ = false;
  std::optional<can::UpdateReply> last_reply_;
  std::string error_;
  std::optional<hal::CanFrame> held_;
  can::UpdateBegin begin_{};
  std::uint32_t freshness_ = 0;  // the next freshness value to send (authenticated)
  std::uint64_t sync_sent_us_ = 0;
  std::uint64_t sync_started_us_ = 0;
};

// A reply's meaning in words: "invalid_image: the app's validator refused the image (reason 23: ...)".
std::string describe_reply(const can::UpdateReply& r);

}  // namespace pvg::host
