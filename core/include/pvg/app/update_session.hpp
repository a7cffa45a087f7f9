// The app's image update over the bus: the host link's update commands
// (pvg/can/update_messages.hpp) over the app's ISO-TP endpoint on 0x6A0/0x6A1, written
// into the inactive A/B slot through the non-blocking flash (hal::Flash start/poll).
//
//   begin   check (size, newer than the running image, no session open, no trial
//           pending), then erase the inactive slot, its commit record's sector first: from
//           the first erase on that slot cannot boot
//   data    program the piece at the next offset, hashing it on the way
//   commit  SHA-256 of every byte received against begin's, the full validator over the
//           slot (image/validate.hpp, run as a job of bounded steps: image::SealJob) and
//           the board's rules (image_rules.hpp: the app's one rule set, as its boot
//           applies them), the header's sequence against begin's; then the commit record
//           (a trial: the next boot runs it on trial, the app confirms or reverts it,
//           image_boot.hpp). While it verifies, an abort ends the session (nothing
//           committed), status is answered, and anything else is answered busy.
//   abort, a failure, or no request for `idle_timeout_us`: the session ends, the inactive
//           slot stays uncommitted (it cannot boot), the running image and the loaded
//           guides are never touched
//
// Per-poll budget (the app polls it only in polls that ran no control cycle): at most one
// flash operation started or finished, at most `program_chunk_bytes` hashed and programmed,
// at most one step of commit's validator (384 bytes hashed, or one bounded part of the
// Ed25519 equation, or one guide checked: validate.hpp), at most kMaxFramesPerPoll ISO-TP
// frames sent. docs/can-protocol.md, "Image update", and docs/timing.md, "A signed
// commit in steps", measure the largest step.
// RAM: the session holds the validator job (job_, sizeof(image::SealJob<>), 4 016 B on the
// M4F); the image index commit loads (for the board rules and the hot swap, which reads
// the guides back from the slot) is the store's own (UpdateStore::model_storage:
// ImageBoot's, which a boot reloads), so a board keeps no model of its own beside the
// engine's guides. Boards without uploads attach no session and pay nothing.
// Rate limit: the app's receiver asks the uploader for `st_min_us` between consecutive
// frames and a flow control every `block_size` frames. No heap, never blocks.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "pvg/app/bus_port.hpp"
#include "pvg/app/command_auth.hpp"
#include "pvg/app/image_rules.hpp"
#include "pvg/can/isotp.hpp"
#include "pvg/can/profile.hpp"
#include "pvg/can/update_messages.hpp"
#include "pvg/crypto/sha256.hpp"
#include "pvg/hal/flash.hpp"
#include "pvg/image/slots.hpp"

namespace pvg::app {

// What the session needs of the board's A/B slots (ImageBoot implements it on its ImageSlots).
class UpdateStore {
 public:
  virtual image::UpdateResult update_area(std::uint32_t total_size, image::UpdateArea& out) noexcept = 0;
  // ImageSlots::start_seal / finish_seal: commit's verify as a job of bounded steps
  // (the session runs job.step() in between, one per poll), the image's index loaded into
  // `scratch`.
  virtual image::UpdateResult start_seal(const image::UpdateArea& area, std::uint32_t total_size,
                                         image::SealJob<DefaultLimits>& job,
                                         image::ImageIndex<DefaultLimits>& scratch) noexcept = 0;
  virtual image::UpdateResult finish_seal(const image::SealJob<DefaultLimits>& job,
                                          std::array<std::uint8_t, image::kCommitRecordBytes>& record,
                                          std::uint32_t& sequence) noexcept = 0;
  virtual std::uint32_t running_sequence() const noexcept = 0;
  // The board's one image index, into which commit loads the uploaded image's (ImageBoot's:
  // the running image's until then; the running image is known by its header and guide
  // ids from its boot on). nullptr: none for DefaultLimits here, and begin is refused
  // (bad_layout). storage_loads() counts the boots that reloaded it: a committed index is
  // the session's only while that count stands.
  virtual image::ImageIndex<DefaultLimits>* model_storage() noexcept = 0;
  virtual std::uint32_t storage_loads() const noexcept = 0;

 protected:
  UpdateStore() = default;
  UpdateStore(const UpdateStore&) = default;
  UpdateStore& operator=(const UpdateStore&) = default;
  ~UpdateStore() = default;
};

struct UpdateConfig {
  can::BusProfile profile = can::BusProfile::fd;  // FD: 64-byte ISO-TP frames; classic: 8
  std::uint32_t idle_timeout_us = 5'000'000;      // a session with no request for this long ends [µs]
  std::uint32_t program_chunk_bytes = 256;        // per program operation started [bytes] (a multiple of 64)
  std::uint32_t st_min_us = 1000;                 // asked of the uploader between its frames [µs]
  std::uint8_t block_size = 16;                   // frames per flow control asked of the uploader
  std::uint32_t n_cr_us = 1'000'000;              // ISO-TP N_Cr of the app's receiver [µs]
};

// True when the session can run with `c`: a chunk that is a non-zero multiple of 64 bytes
// (every program unit divides 64, slots.hpp's layout_ok) and a non-zero timeout.
constexpr bool is_valid(const UpdateConfig& c) noexcept {
  return c.program_chunk_bytes != 0 && c.program_chunk_bytes % can::kUpdateDataAlignBytes == 0 &&
         c.idle_timeout_us != 0;
}

// The board's rules for an image (image_rules.hpp: check_image_on_board for the board's
// configuration), as the app gives them to the session: image::Reason::ok or a board_* reason.
using BoardRule = image::Reason (*)(const void* context, const ImageFacts& facts) noexcept;

class UpdateSession {
 public:
  static constexpr int kMaxFramesPerPoll = 2;  // ISO-TP frames (FCs, replies) sent per poll

  UpdateSession(hal::Flash& flash, UpdateStore& store, const UpdateConfig& config) noexcept;
  UpdateSession(const UpdateSession&) = delete;
  UpdateSession& operator=(const UpdateSession&) = delete;

  // The board rules commit applies after the validator (the app sets them: attach_update).
  void set_board_rule(BoardRule rule, const void* context) noexcept {
    board_rule_ = rule;
    board_context_ = context;
  }

  // With a MAC key: begin, data, commit and abort are acted on only when authentic and
  // fresh (command_auth.hpp); any other is answered not_authentic and changes nothing.
  void attach_auth(CommandAuth& auth) noexcept { auth_ = &auth; }

  // A frame from the bus: true when it was the update link's (0x6A0), taken.
  bool on_frame(const hal::CanFrame& f) noexcept;
  // The session's work for this poll, within the budget; frames out through `port`.
  void poll(hal::Micros now_us, BusPort& port) noexcept;

  can::UpdateState state() const noexcept { return state_; }
  bool open() const noexcept { return state_ != can::UpdateState::idle; }
  std::uint32_t received() const noexcept { return programmed_; }
  // What ended the last session (ok: committed or aborted, or none ended yet).
  can::UpdateCode last_end() const noexcept { return last_end_; }
  std::uint32_t commits() const noexcept { return commits_; }
  // The validator steps the last (or current) commit's verify ran, one per idle poll.
  std::uint32_t verify_steps() const noexcept { return verify_steps_; }
  int target_slot() const noexcept { return area_.slot; }
  const can::IsoTpLink& link() const noexcept { return link_; }
  // The image the last commit wrote, validated, in target_slot(): its index (in the store's
  // model storage; the Gaussians stay in the slot), until the next begin, take_committed() (the app's hot swap,
  // guide_swap.hpp) or a boot that reloads the storage; nullptr when none.
  const image::ImageIndex<DefaultLimits>* committed() const noexcept {
    return committed_ && store_->storage_loads() == committed_loads_ ? model_ : nullptr;
  }
  void take_committed() noexcept { committed_ = false; }
  const UpdateConfig& config() const noexcept { return config_; }

 private:
  // The request's kind, its security bit cleared, and `m` narrowed to the request inside
  // its authentication. With a MAC key, false (and answered not_authentic) unless the
  // request is authentic and fresh.
  bool authentic(std::span<const std::uint8_t>& m, can::UpdateKind& kind) noexcept;
  void on_request(hal::Micros now) noexcept;
  void begin(std::span<const std::uint8_t> m) noexcept;
  void data(std::span<const std::uint8_t> m) noexcept;
  void commit() noexcept;
  void step_erase(hal::Micros now) noexcept;
  void step_program(hal::Micros now) noexcept;
  void step_verify(hal::Micros now) noexcept;
  void verify_request() noexcept;  // a request while verifying
  void judge_sealed() noexcept;     // the validator's verdict, the sequence, the board rules
  void step_commit_done() noexcept;
  void finish_flash_operation(hal::Micros now) noexcept;
  // Replies to the request held and releases it.
  void reply(can::UpdateKind kind, can::UpdateCode code, std::uint8_t detail = 0) noexcept;
  // Ends the session with `code` and replies with it.
  void end(can::UpdateKind kind, can::UpdateCode code, std::uint8_t detail = 0) noexcept;
  void send_frames(hal::Micros now, BusPort& port) noexcept;

  hal::Flash* flash_;
  UpdateStore* store_;
  UpdateConfig config_;
  can::IsoTpEndpoint<can::kUpdateMaxRequestBytes> link_;

  can::UpdateState state_ = can::UpdateState::idle;
  can::UpdateCode last_end_ = can::UpdateCode::ok;
  bool request_held_ = false;  // a request taken from the link, not answered yet
  bool op_pending_ = false;    // a flash operation started, not finished
  hal::Micros last_request_us_ = 0;  // the last request, or the app's last poll working on one
  std::uint32_t commits_ = 0;

  image::UpdateArea area_{};
  std::uint32_t size_ = 0;        // announced [bytes]
  std::uint32_t sequence_ = 0;    // announced
  crypto::Sha256Digest sha256_{};  // announced
  crypto::Sha256 hash_{};          // of the bytes received
  std::uint32_t erased_ = 0;       // sectors erased so far
  std::uint32_t programmed_ = 0;   // image bytes programmed [bytes]
  // The data request being programmed: its bytes (in the link's buffer) and how far.
  std::span<const std::uint8_t> piece_{};
  std::uint32_t piece_done_ = 0;
  std::array<std::uint8_t, can::kUpdateDataAlignBytes> tail_{};  // the last partial unit, padded
  std::array<std::uint8_t, image::kCommitRecordBytes> record_{};
  image::ImageIndex<DefaultLimits>* model_ = nullptr;  // commit: the store's model storage, loaded with the upload's index
  image::SealJob<DefaultLimits> job_{};          // commit: the validator, in steps
  bool job_running_ = false;  // commit: job_ started, its verdict not judged yet
  std::uint32_t verify_steps_ = 0;
  CommandAuth* auth_ = nullptr;
  BoardRule board_rule_ = nullptr;
  const void* board_context_ = nullptr;
  bool sealed_ = false;  // commit: hash and validator passed, record_ built
  bool committed_ = false;  // a commit succeeded; *model_ is its index (committed())
  std::uint32_t committed_loads_ = 0;  // the store's storage_loads() at that commit

  std::array<std::uint8_t, can::kUpdateReplyBytes> reply_{};
  hal::CanFrame held_frame_{};  // a frame the port refused, sent again first
  bool frame_held_ = false;
};

}  // namespace pvg::app
