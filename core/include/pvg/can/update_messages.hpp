// The image update commands of the host link, carried as ISO-TP messages (isotp.hpp):
// requests host → app on 0x6A0, replies app → host on 0x6A1. The one definition of their
// bytes, used by the app's update session (pvg/app/update_session.hpp) and the host's
// uploader (pvg/host/image_uploader.hpp). All fields little-endian.
//
//   request  [kind] then, by kind:
//     1 begin   UpdateBegin       size, sequence, SHA-256 of the whole image
//     2 data    UpdateDataHeader  offset, then 1..kUpdateMaxDataBytes image bytes
//     3 commit  –                 verify size + SHA-256, validate, commit as the trial image
//     4 abort   –                 end the session; the inactive slot stays invalid
//     5 status  –                 the session's state (no effect)
//   reply    UpdateReply          one per request, once the app has carried it out
//
// One request at a time: the host waits for the reply before the next one. While the app
// works on a request (erasing, programming, validating) it holds the message, and its
// ISO-TP receiver answers a new first frame with FC WAIT.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pvg/wire/wire_io.hpp"

namespace pvg::can {

enum class UpdateKind : std::uint8_t { begin = 1, data = 2, commit = 3, abort = 4, status = 5 };

// What a request came to (UpdateReply::result). `detail` carries more for some.
enum class UpdateCode : std::uint8_t {
  ok = 0,                  // done: begin — the inactive slot is erased and the session open; data — the
                           // bytes are programmed; commit — committed as the trial image the next boot runs;
                           // abort — the session ended; status — see detail (UpdateState) and received
  busy = 1,                // begin while a session is open (a second uploader): the open one goes on
  no_session = 2,          // data, commit or abort without an open session
  bad_request = 3,         // unknown kind, or a message of the wrong length for its kind
  bad_size = 4,            // begin: size below the smallest image or above the inactive slot's capacity
  not_newer = 5,           // begin: sequence not above the running image's
  trial_pending = 6,       // begin: the running image is an unconfirmed trial; its fallback is the inactive slot
  out_of_order = 7,        // data: offset is not the next byte expected (`received` says which is)
  overrun = 8,             // data: bytes beyond the announced size; the session ends
  misaligned = 9,          // data: length not a multiple of kUpdateDataAlignBytes, and not the last piece
  incomplete = 10,         // commit before every announced byte arrived (the session stays open)
  sha_mismatch = 11,       // commit: the bytes received do not hash to begin's SHA-256; the session ends
  invalid_image = 12,      // commit: the validator refused the image (detail: image::Reason); the session ends
  sequence_mismatch = 13,  // commit: the image header's sequence is not begin's; the session ends
  flash_error = 14,        // an erase, program or read failed (detail: hal::FlashStatus); the session ends
  commit_failed = 15,      // commit: the commit record did not read back as written; the session ends
  timed_out = 16,          // status: the last session ended because no request came for idle_timeout_us
  unavailable = 17,        // begin: no image runs (nothing booted), or the slot layout does not fit the flash
  not_authentic = 18,      // with a MAC key: the request was not acted on (detail: SecOcVerdict, secured_messages.hpp)
};

constexpr const char* to_string(UpdateCode c) noexcept {
  switch (c) {
    case UpdateCode::ok: return "ok";
    case UpdateCode::busy: return "busy: another update session is open";
    case UpdateCode::no_session: return "no update session is open";
    case UpdateCode::bad_request: return "malformed update request";
    case UpdateCode::bad_size: return "image size does not fit the inactive slot";
    case UpdateCode::not_newer: return "image sequence is not newer than the running image";
    case UpdateCode::trial_pending: return "the running image is an unconfirmed trial";
    case UpdateCode::out_of_order: return "data offset is not the next byte expected";
    case UpdateCode::overrun: return "more bytes than announced";
    case UpdateCode::misaligned: return "data length is not a multiple of the alignment";
    case UpdateCode::incomplete: return "commit before every announced byte arrived";
    case UpdateCode::sha_mismatch: return "the bytes received do not match the announced SHA-256";
    case UpdateCode::invalid_image: return "the app's validator refused the image";
    case UpdateCode::sequence_mismatch: return "the image's sequence is not the announced one";
    case UpdateCode::flash_error: return "flash operation failed";
    case UpdateCode::commit_failed: return "the commit record did not read back";
    case UpdateCode::timed_out: return "the session timed out";
    case UpdateCode::unavailable: return "no running image or no usable slot layout";
    case UpdateCode::not_authentic: return "refused: not an authentic, fresh request (MAC key provisioned)";
  }
  return "unknown update result";
}

// Where the app's session stands (UpdateReply::detail of a status reply).
enum class UpdateState : std::uint8_t {
  idle = 0,        // no session
  erasing = 1,     // begin: erasing the inactive slot
  receiving = 2,   // waiting for the next request
  programming = 3, // data: programming the bytes
  verifying = 4,   // commit: SHA-256 and the validator
  committing = 5,  // commit: programming and reading back the commit record
};

inline constexpr std::size_t kUpdateMaxDataBytes = 1024;  // image bytes per data request
inline constexpr std::size_t kUpdateDataAlignBytes = 64;  // every data piece but the last: a multiple of this

struct UpdateBegin {
  using IsWireRecord = void;
  std::uint8_t kind = static_cast<std::uint8_t>(UpdateKind::begin);
  std::uint32_t size = 0;                  // of the image [bytes]
  std::uint32_t sequence = 0;              // the image header's sequence
  std::array<std::uint8_t, 32> sha256{};   // of all `size` bytes
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.kind, {"Kind"});
    io(r.size, {"Size"});
    io(r.sequence, {"Sequence"});
    io(r.sha256, {"Sha256"});
  }
};

struct UpdateDataHeader {
  using IsWireRecord = void;
  std::uint8_t kind = static_cast<std::uint8_t>(UpdateKind::data);
  std::uint32_t offset = 0;  // of the first byte that follows, in the image [bytes]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.kind, {"Kind"});
    io(r.offset, {"Offset"});
  }
};

struct UpdateReply {
  using IsWireRecord = void;
  std::uint8_t kind = 0;      // the request's UpdateKind (0: the request was unreadable)
  std::uint8_t result = 0;    // UpdateCode
  std::uint8_t detail = 0;    // invalid_image: image::Reason; flash_error: hal::FlashStatus; status: UpdateState
  std::uint32_t received = 0; // image bytes programmed in this session so far [bytes]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.kind, {"Kind"});
    io(r.result, {"Result"});
    io(r.detail, {"Detail"});
    io(r.received, {"Received"});
  }
};

inline constexpr std::size_t kUpdateBeginBytes = wire::size_of<UpdateBegin>();
inline constexpr std::size_t kUpdateDataHeaderBytes = wire::size_of<UpdateDataHeader>();
inline constexpr std::size_t kUpdateReplyBytes = wire::size_of<UpdateReply>();
// The longest request: a data header and a full piece.
inline constexpr std::size_t kUpdateMaxRequestBytes = kUpdateDataHeaderBytes + kUpdateMaxDataBytes;
static_assert(kUpdateBeginBytes == 41 && kUpdateDataHeaderBytes == 5);
static_assert(kUpdateReplyBytes == 7, "a reply fits one classic single frame");
static_assert(kUpdateMaxDataBytes % kUpdateDataAlignBytes == 0);

// Encoders: the bytes written into `out`; 0 when it is too small.
inline std::size_t encode_update_begin(const UpdateBegin& b, std::span<std::uint8_t> out) noexcept {
  return wire::encode(b, out) ? kUpdateBeginBytes : 0;
}
inline std::size_t encode_update_data(std::uint32_t offset, std::span<const std::uint8_t> bytes,
                                      std::span<std::uint8_t> out) noexcept {
  if (bytes.size() > kUpdateMaxDataBytes || out.size() < kUpdateDataHeaderBytes + bytes.size()) return 0;
  if (!wire::encode(UpdateDataHeader{static_cast<std::uint8_t>(UpdateKind::data), offset}, out)) return 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) out[kUpdateDataHeaderBytes + i] = bytes[i];
  return kUpdateDataHeaderBytes + bytes.size();
}
// commit, abort and status: the kind byte alone.
inline std::size_t encode_update_simple(UpdateKind k, std::span<std::uint8_t> out) noexcept {
  if (out.empty()) return 0;
  out[0] = static_cast<std::uint8_t>(k);
  return 1;
}
inline bool decode_update_reply(std::span<const std::uint8_t> in, UpdateReply& r) noexcept {
  return in.size() == kUpdateReplyBytes && wire::decode(in, r);
}

}  // namespace pvg::can
