// Two image slots (A/B) in the board's image flash, so an update can never leave the
// board without guides.
//
// A slot = `sector_count` whole sectors. The image is programmed from the slot's start;
// the slot's last 64 bytes hold its commit record, which names the image it commits by
// size, sequence and SHA-256.
//
// Boot: a slot counts when its commit record matches, byte for byte, the record of the
// image in the slot and that image passes the full validator. The counting slot with the
// largest sequence runs (ties: slot 0).
//
// Update (begin_update / write / finish_update):
//   1. erase the slot that is not running, its last sector (the commit record) first;
//   2. program the new image;
//   3. verify: read it back through the full validator, check it is newer;
//   4. commit: program the 64-byte commit record in one write, read it back.
// The running slot is never erased or programmed, and the model loaded from it is not
// touched, so it stays in use until the new image is whole and committed.
//
// Power cuts: until step 4 completes the target slot cannot count (its commit area is
// erased or holds a partial record), so boot runs the old image. A torn step 4 leaves a
// record whose last byte is still erased; the record's last byte is 0x5A, never 0xFF, so a
// torn record never equals a complete one. Once the record is whole the image under it
// was already verified. docs/image-format.md gives the full argument.
//
// Trial boot (test and confirm, as MCUboot's): an update committed while another image
// runs is committed as a *trial*. The first boot that picks it writes its attempt mark
// before loading it; the app confirms it (confirm(): the confirm mark) once it ran
// healthily. A trial that carries an attempt mark but no confirm mark was started and
// never confirmed (refused, faulted, reset, power cut): boot never picks it again and
// runs the other slot, so a bad update reverts without a manual step. The marks are two
// more 64-byte records below the commit record, written once each (NOR: no rewrite).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>

#include "pvg/hal/flash.hpp"
#include "pvg/image/validate.hpp"

namespace pvg::image {

inline constexpr std::uint32_t kCommitMagic = 0x43475650u;  // the bytes "PVGC" as a LE u32
inline constexpr std::uint32_t kCommitSeal = 0x5A5AC0DEu;   // last on the wire; its last byte 0x5A
inline constexpr std::uint32_t kAttemptMagic = 0x54475650u;  // "PVGT": a trial was started
inline constexpr std::uint32_t kConfirmMagic = 0x4B475650u;  // "PVGK": a trial was confirmed

// CommitRecord::flags. 0 is a permanent commit, as every record before trials were added.
inline constexpr std::uint32_t kCommitFlagTrial = 1u << 0;  // boot runs it once on trial (slots.hpp)

// The commit record, and in the same form (another magic) the trial's attempt and
// confirm marks: each names the image it is for, so no record can vouch for another image.
struct CommitRecord {
  using IsWireRecord = void;
  std::uint32_t magic = kCommitMagic;
  std::uint32_t total_size = 0;  // of the committed image [bytes]
  std::uint32_t sequence = 0;    // the image header's sequence
  std::uint32_t flags = 0;       // kCommitFlag*; other bits 0
  std::array<std::uint8_t, 32> image_sha256{};  // the image's trailer
  std::array<std::uint8_t, 12> reserved{};
  std::uint32_t seal = kCommitSeal;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.magic);
    io(r.total_size);
    io(r.sequence);
    io(r.flags);
    io(r.image_sha256);
    io(r.reserved);
    io(r.seal);
  }
};

inline constexpr std::uint32_t kCommitRecordBytes = static_cast<std::uint32_t>(wire::size_of<CommitRecord>());
static_assert(kCommitRecordBytes == 64 && wire::offset_of(&CommitRecord::image_sha256) == 16 &&
              wire::offset_of(&CommitRecord::seal) == 60);
// A torn record keeps its last byte erased (0xFF); a whole one ends in the seal's top byte.
static_assert((kCommitSeal >> 24) != 0xFFu, "the commit record's last byte must differ from erased flash");
// The slot's last 192 bytes: confirm mark, attempt mark, commit record (the commit record
// where it always was, so slots written before trials existed still read).
inline constexpr std::uint32_t kTrailerAreaBytes = 3 * kCommitRecordBytes;

struct SlotLayout {
  std::array<std::uint32_t, 2> first_sector{};  // of slot 0 and slot 1
  std::uint32_t sector_count = 0;               // per slot
};

// Slot 0 = the first half of the sectors, slot 1 = the second half.
constexpr SlotLayout split_in_halves(const hal::FlashGeometry& g) noexcept {
  return SlotLayout{{0, g.sector_count / 2}, g.sector_count / 2};
}

enum class SlotState : std::uint8_t {
  empty,            // the commit area is erased: nothing committed (or an update under way)
  uncommitted,      // the commit area holds something that is not a commit record (torn commit)
  invalid_image,    // a commit record, but the image fails the validator (SlotReport::image)
  commit_mismatch,  // a commit record that does not describe the image in the slot
  unreadable,       // the flash refused a read (SlotReport::flash)
  valid,
  trial_failed,     // a trial image that was started and never confirmed: it does not run again
};

constexpr const char* to_string(SlotState s) noexcept {
  switch (s) {
    case SlotState::empty: return "empty";
    case SlotState::uncommitted: return "uncommitted";
    case SlotState::invalid_image: return "invalid image";
    case SlotState::commit_mismatch: return "commit record does not match the image";
    case SlotState::unreadable: return "unreadable";
    case SlotState::valid: return "valid";
    case SlotState::trial_failed: return "trial image started and never confirmed";
  }
  return "unknown slot state";
}

// Where a valid slot stands in test and confirm.
enum class TrialState : std::uint8_t {
  permanent,  // committed for good (the first image on an empty board, or a confirmed trial)
  pending,    // a trial not booted yet: the next boot runs it
  started,    // a trial booted (attempt mark written), not confirmed yet
};

constexpr const char* to_string(TrialState t) noexcept {
  switch (t) {
    case TrialState::permanent: return "permanent";
    case TrialState::pending: return "trial, not booted yet";
    case TrialState::started: return "trial started, not confirmed";
  }
  return "unknown trial state";
}

struct SlotReport {
  SlotState state = SlotState::empty;
  TrialState trial = TrialState::permanent;     // for valid
  ImageError image{};                           // for invalid_image
  hal::FlashStatus flash = hal::FlashStatus::ok;  // for unreadable
  std::uint32_t sequence = 0;                   // for valid
};

struct BootResult {
  int slot = -1;  // the slot running now; −1: no slot holds a valid committed image
  std::array<SlotReport, 2> slots{};
  bool ok() const noexcept { return slot >= 0; }
};

enum class UpdateStatus : std::uint8_t {
  ok = 0,
  bad_layout,     // the slot layout does not fit the flash geometry
  not_booted,     // boot() has not run, so which slot is running is unknown
  busy,           // begin_update() while an update is open
  no_update,      // write() or finish_update() without an open update
  bad_size,       // announced size below the smallest image or above the slot capacity
  overrun,        // more bytes than announced
  incomplete,     // finish_update() before all announced bytes arrived
  flash_error,    // an erase, program or read failed (UpdateResult::flash)
  invalid_image,  // the image as programmed fails the validator (UpdateResult::image)
  not_newer,      // its sequence is not above the running image's
  commit_failed,  // the commit record (or a trial mark) did not read back as written
  trial_pending,  // begin_update() while the running image is an unconfirmed trial: its
                  // fallback is in the other slot, which an update would overwrite
};

constexpr const char* to_string(UpdateStatus s) noexcept {
  switch (s) {
    case UpdateStatus::ok: return "ok";
    case UpdateStatus::bad_layout: return "slot layout does not fit the flash";
    case UpdateStatus::not_booted: return "boot() must run before an update";
    case UpdateStatus::busy: return "an update is already open";
    case UpdateStatus::no_update: return "no update is open";
    case UpdateStatus::bad_size: return "image size does not fit a slot";
    case UpdateStatus::overrun: return "more bytes than announced";
    case UpdateStatus::incomplete: return "fewer bytes than announced";
    case UpdateStatus::flash_error: return "flash operation failed";
    case UpdateStatus::invalid_image: return "image rejected by the validator";
    case UpdateStatus::not_newer: return "image sequence is not newer than the running image";
    case UpdateStatus::commit_failed: return "commit record did not read back";
    case UpdateStatus::trial_pending: return "the running image is an unconfirmed trial: confirm it first";
  }
  return "unknown update status";
}

struct UpdateResult {
  UpdateStatus status = UpdateStatus::ok;
  hal::FlashStatus flash = hal::FlashStatus::ok;
  ImageError image{};
  int slot = -1;  // the slot written
  bool ok() const noexcept { return status == UpdateStatus::ok; }
};

// Where an update driven from outside (the app's non-blocking update session,
// pvg/app/update_session.hpp) writes: the inactive slot's sectors and addresses. It erases
// the commit record's sector first and programs the image from `base`, as begin_update /
// write do, then asks seal_update() for the commit record.
struct UpdateArea {
  int slot = -1;
  std::uint32_t first_sector = 0;
  std::uint32_t sector_count = 0;
  std::uint32_t base = 0;            // the slot's first byte
  std::uint32_t commit_address = 0;  // the commit record's first byte
};

// A window of the flash as a validator byte source.
class FlashSource {
 public:
  FlashSource() noexcept = default;  // reads nothing
  FlashSource(hal::Flash& flash, std::uint32_t base, std::uint32_t size) noexcept
      : flash_(&flash), base_(base), size_(size) {}
  std::uint32_t size() const noexcept { return size_; }
  bool read(std::uint32_t offset, std::span<std::uint8_t> out) const noexcept {
    if (flash_ == nullptr || offset > size_ || out.size() > size_ - offset) return false;
    return flash_->read(base_ + offset, out) == hal::FlashStatus::ok;
  }

 private:
  hal::Flash* flash_ = nullptr;
  std::uint32_t base_ = 0;
  std::uint32_t size_ = 0;
};
static_assert(ByteSource<FlashSource>);

template <typename L>
class ImageSlots;

// An update's verify as a job of bounded steps (ImageSlots::start_seal, step() until
// true, ImageSlots::finish_seal): the full validator over the slot (validate.hpp's
// Validator, the same steps as seal_update runs in one call), the model loaded into the
// caller's scratch model on the way. It holds its own flash window and a copy of the
// board's policy, so nothing it points to moves while it runs; it reads only. Not
// copyable (the validator points into it). State: sizeof(SealJob), 4 016 bytes on the M4F.
template <typename L = DefaultLimits>
class SealJob {
 public:
  SealJob() noexcept = default;
  SealJob(const SealJob&) = delete;
  SealJob& operator=(const SealJob&) = delete;

  // One validator step; true once the verdict is in (ImageSlots::finish_seal).
  bool step() noexcept { return validator_.step(); }
  bool done() const noexcept { return validator_.done(); }
  bool started() const noexcept { return slot_ >= 0; }

 private:
  friend class ImageSlots<L>;
  FlashSource source_{};
  ImagePolicy policy_{};
  detail::Validator<L, FlashSource> validator_{};
  int slot_ = -1;
};

template <typename L = DefaultLimits>
class ImageSlots {
 public:
  static constexpr std::uint32_t kMaxProgramUnit = kCommitRecordBytes;

  ImageSlots(hal::Flash& flash, SlotLayout layout) noexcept : flash_(flash), layout_(layout) {}

  // Both slots inside the flash, disjoint, whole program units, room for an image.
  bool layout_ok() const noexcept {
    const hal::FlashGeometry g = flash_.geometry();
    const std::uint32_t unit = g.program_unit_bytes;
    if (layout_.sector_count == 0 || g.sector_size_bytes == 0 || unit == 0 || unit > kMaxProgramUnit) return false;
    if (kCommitRecordBytes % unit != 0 || g.sector_size_bytes % unit != 0) return false;
    for (const std::uint32_t first : layout_.first_sector) {
      if (std::uint64_t{first} + layout_.sector_count > g.sector_count) return false;
    }
    const std::uint32_t a = layout_.first_sector[0], b = layout_.first_sector[1];
    if (a < b + layout_.sector_count && b < a + layout_.sector_count) return false;  // overlap
    const std::uint64_t slot = std::uint64_t{layout_.sector_count} * g.sector_size_bytes;
    return slot >= kMinImageBytes + kTrailerAreaBytes && slot <= 0xFFFFFFFFu;
  }

  // The largest image an update may write into a slot [bytes] (below the trial marks and
  // the commit record).
  std::uint32_t capacity_bytes() const noexcept { return slot_bytes() - kTrailerAreaBytes; }

  // Judges one slot without loading it.
  SlotReport inspect(int slot) noexcept {
    SlotReport report;
    (void)judge(slot, report, static_cast<ImageIndex<L>*>(nullptr));
    return report;
  }

  // The bytes of `slot`'s image, as boot and an update's seal read them: where an index
  // they loaded reads its guides back (read_guide). Empty for a slot out of the layout.
  FlashSource image_source(int slot) noexcept {
    if (slot < 0 || slot > 1 || !layout_ok()) return {};
    return FlashSource(flash_, slot_base(slot), slot_bytes() - kCommitRecordBytes);
  }

  // Loads the newest valid committed image into `out` and makes its slot the running one.
  // `out` is untouched when no slot is valid. A trial that was never booted gets its
  // attempt mark first (a slot whose mark does not write is passed over: it could not
  // revert); a trial started before and never confirmed is `trial_failed` and passed over.
  // The winner is validated again while it is copied; should that fail (the flash changed
  // since the scan) the other slot is tried, and if none loads `out` is left partly
  // written and the result says no slot runs.
  // `out` is a board's index (ImageIndex: the guides' Gaussians stay in the slot, read
  // back through image_source()) or, on the host, a whole ImageModel.
  template <typename Out>
  BootResult boot(Out& out) noexcept {
    BootResult result;
    booted_ = true;
    running_ = -1;
    running_trial_ = false;
    if (!layout_ok()) return result;
    for (int i = 0; i < 2; ++i) result.slots[static_cast<std::size_t>(i)] = inspect(i);
    const auto valid = [&](int i) { return result.slots[static_cast<std::size_t>(i)].state == SlotState::valid; };
    const auto seq = [&](int i) { return result.slots[static_cast<std::size_t>(i)].sequence; };
    std::array<int, 2> order = {0, 1};
    if (valid(1) && (!valid(0) || seq(1) > seq(0))) order = {1, 0};
    for (const int i : order) {
      if (!valid(i)) continue;
      SlotReport& scanned = result.slots[static_cast<std::size_t>(i)];
      const bool trial = scanned.trial == TrialState::pending;
      if (trial && !write_mark(i, kAttemptMagic)) {
        scanned.state = SlotState::trial_failed;  // unmarked it could not revert: not run
        continue;
      }
      SlotReport again;
      (void)judge(i, again, &out);
      // The trial just marked reads as started: that is the one to run now.
      const bool loaded = again.state == SlotState::valid || (trial && again.state == SlotState::trial_failed);
      if (loaded && again.sequence == seq(i)) {
        running_ = i;
        running_sequence_ = again.sequence;
        running_trial_ = trial;
        result.slot = i;
        break;
      }
      scanned = again;  // the flash changed since the scan
    }
    return result;
  }

  // What the board trusts (its key area and security counter, trust.hpp): every image
  // boot, inspect and an update judge passes it. Default: no keys, counter 0.
  void set_policy(const ImagePolicy& policy) noexcept { policy_ = policy; }
  const ImagePolicy& policy() const noexcept { return policy_; }

  bool booted() const noexcept { return booted_; }
  int running_slot() const noexcept { return running_; }
  std::uint32_t running_sequence() const noexcept { return running_sequence_; }
  // The running image is a trial this boot started and nobody confirmed yet.
  bool running_trial() const noexcept { return running_trial_; }
  bool update_open() const noexcept { return open_; }

  // Confirms the running trial (one 64-byte program and its read-back): from now on boot
  // treats it as permanent. Nothing to do (ok) when the running image is not a trial. A
  // power cut before the mark is whole leaves the trial unconfirmed: the next boot reverts.
  UpdateResult confirm() noexcept {
    if (!booted_ || running_ < 0) return {UpdateStatus::not_booted};
    if (!running_trial_) return {UpdateStatus::ok, hal::FlashStatus::ok, {}, running_};
    std::array<std::uint8_t, kCommitRecordBytes> record{};
    if (!running_record(kConfirmMagic, record)) return {UpdateStatus::commit_failed, hal::FlashStatus::ok, {}, running_};
    const std::uint32_t at = confirm_address(running_);
    if (const auto s = flash_.program(at, record); s != hal::FlashStatus::ok) {
      return {UpdateStatus::flash_error, s, {}, running_};
    }
    std::array<std::uint8_t, kCommitRecordBytes> back{};
    if (const auto s = flash_.read(at, back); s != hal::FlashStatus::ok) return {UpdateStatus::flash_error, s, {}, running_};
    if (back != record) return {UpdateStatus::commit_failed, hal::FlashStatus::ok, {}, running_};
    running_trial_ = false;
    return {UpdateStatus::ok, hal::FlashStatus::ok, {}, running_};
  }

  // Starts an update of `total_size` bytes into the slot that is not running: erases it.
  UpdateResult begin_update(std::uint32_t total_size) noexcept {
    if (!layout_ok()) return {UpdateStatus::bad_layout};
    if (!booted_) return {UpdateStatus::not_booted};
    if (open_) return {UpdateStatus::busy};
    if (running_trial_) return {UpdateStatus::trial_pending};
    if (total_size < kMinImageBytes || total_size > capacity_bytes()) return {UpdateStatus::bad_size};
    target_ = running_ == 0 ? 1 : 0;
    expected_ = total_size;
    programmed_ = 0;
    staged_ = 0;
    const std::uint32_t first = layout_.first_sector[static_cast<std::size_t>(target_)];
    const std::uint32_t last = first + layout_.sector_count - 1;
    // The commit record's sector first: from the first erase on, this slot cannot count.
    if (const auto s = flash_.erase_sector(last); s != hal::FlashStatus::ok) return failed(s);
    for (std::uint32_t sector = first; sector < last; ++sector) {
      if (const auto s = flash_.erase_sector(sector); s != hal::FlashStatus::ok) return failed(s);
    }
    open_ = true;
    return {UpdateStatus::ok, hal::FlashStatus::ok, {}, target_};
  }

  // The next bytes of the image, in order, in chunks of any size.
  UpdateResult write(std::span<const std::uint8_t> bytes) noexcept {
    if (!open_) return {UpdateStatus::no_update};
    if (bytes.size() > expected_ - received()) {
      open_ = false;
      return {UpdateStatus::overrun, hal::FlashStatus::ok, {}, target_};
    }
    const std::uint32_t unit = flash_.geometry().program_unit_bytes;
    while (!bytes.empty()) {
      if (staged_ > 0 || bytes.size() < unit) {
        const std::size_t take = std::min<std::size_t>(unit - staged_, bytes.size());
        std::copy_n(bytes.begin(), take, stage_.begin() + staged_);
        staged_ += static_cast<std::uint32_t>(take);
        bytes = bytes.subspan(take);
        if (staged_ == unit) {
          if (const auto s = program(std::span<const std::uint8_t>(stage_.data(), unit)); s != hal::FlashStatus::ok) {
            return failed(s);
          }
          staged_ = 0;
        }
      } else {
        const std::size_t whole = bytes.size() / unit * unit;
        if (const auto s = program(bytes.first(whole)); s != hal::FlashStatus::ok) return failed(s);
        bytes = bytes.subspan(whole);
      }
    }
    return {UpdateStatus::ok, hal::FlashStatus::ok, {}, target_};
  }

  // Verifies the image as programmed and commits it.
  UpdateResult finish_update() noexcept {
    if (!open_) return {UpdateStatus::no_update};
    open_ = false;
    if (received() != expected_) return {UpdateStatus::incomplete, hal::FlashStatus::ok, {}, target_};
    const hal::FlashGeometry g = flash_.geometry();
    if (staged_ > 0) {  // the last partial unit, padded with erased bytes (programming those changes nothing)
      std::fill(stage_.begin() + staged_, stage_.begin() + g.program_unit_bytes, g.erased_value);
      if (const auto s = program(std::span<const std::uint8_t>(stage_.data(), g.program_unit_bytes));
          s != hal::FlashStatus::ok) {
        return failed(s);
      }
      staged_ = 0;
    }

    const ImageCheck check =
        check_image<L>(FlashSource(flash_, slot_base(target_), expected_), LengthRule::exact, policy_);
    if (!check.ok()) return {UpdateStatus::invalid_image, hal::FlashStatus::ok, check.error, target_};
    if (running_ >= 0 && !(check.header.sequence > running_sequence_)) {
      return {UpdateStatus::not_newer, hal::FlashStatus::ok, {}, target_};
    }

    // With an image running, the new one is a trial: it must prove itself before it
    // replaces the fallback for good. On an empty board there is nothing to fall back to.
    std::array<std::uint8_t, kCommitRecordBytes> record{};
    wire::encode(commit_record_for(check, kCommitMagic, running_ >= 0 ? kCommitFlagTrial : 0u),
                 std::span<std::uint8_t>(record));
    const std::uint32_t at = commit_address(target_);
    if (const auto s = flash_.program(at, record); s != hal::FlashStatus::ok) return failed(s);
    std::array<std::uint8_t, kCommitRecordBytes> back{};
    if (const auto s = flash_.read(at, back); s != hal::FlashStatus::ok) return failed(s);
    if (back != record) return {UpdateStatus::commit_failed, hal::FlashStatus::ok, {}, target_};
    return {UpdateStatus::ok, hal::FlashStatus::ok, {}, target_};
  }

  // The area an update of `total_size` bytes would write (the slot that is not running),
  // with begin_update's refusals; touches no flash.
  UpdateResult update_area(std::uint32_t total_size, UpdateArea& out) const noexcept {
    if (!layout_ok()) return {UpdateStatus::bad_layout};
    if (!booted_) return {UpdateStatus::not_booted};
    if (open_) return {UpdateStatus::busy};
    if (running_trial_) return {UpdateStatus::trial_pending};
    if (total_size < kMinImageBytes || total_size > capacity_bytes()) return {UpdateStatus::bad_size};
    const int target = running_ == 0 ? 1 : 0;
    out.slot = target;
    out.first_sector = layout_.first_sector[static_cast<std::size_t>(target)];
    out.sector_count = layout_.sector_count;
    out.base = slot_base(target);
    out.commit_address = commit_address(target);
    return {UpdateStatus::ok, hal::FlashStatus::ok, {}, target};
  }

  // finish_update's verify for an image programmed into `area`: the full validator over
  // exactly `total_size` bytes and newer than the running image. On ok `record` holds
  // the commit record to program at area.commit_address (a trial when an image runs) and
  // `sequence` the image's; with `loaded` the model is loaded into it on the way (a
  // scratch model, never the running one). Reads only. start_seal, then the job's
  // steps to the end, then finish_seal.
  template <typename Out = ImageIndex<L>>
  UpdateResult seal_update(const UpdateArea& area, std::uint32_t total_size,
                           std::array<std::uint8_t, kCommitRecordBytes>& record, std::uint32_t& sequence,
                           Out* loaded = nullptr) noexcept {
    SealJob<L> job;
    if (const UpdateResult r = start_seal(area, total_size, job, loaded); !r.ok()) return r;
    while (!job.step()) {
    }
    return finish_seal(job, record, sequence);
  }

  // seal_update in steps: sets `job` up to validate `area` (a slot that is not running);
  // the caller runs job.step() until it returns true (each step bounded, validate.hpp),
  // then finish_seal gives seal_update's result. `job` and `loaded` must stay put until then.
  // `loaded`: an ImageIndex or ImageModel, or nullptr.
  template <typename Out = ImageIndex<L>>
  UpdateResult start_seal(const UpdateArea& area, std::uint32_t total_size, SealJob<L>& job,
                          Out* loaded = nullptr) noexcept {
    job.slot_ = -1;
    if (area.slot < 0 || area.slot > 1 || area.slot == running_) return {UpdateStatus::no_update};
    job.source_ = FlashSource(flash_, area.base, total_size);
    job.policy_ = policy_;
    job.validator_.reset(job.source_, LengthRule::exact, loaded, job.policy_);
    job.slot_ = area.slot;
    return {UpdateStatus::ok, hal::FlashStatus::ok, {}, area.slot};
  }

  UpdateResult finish_seal(const SealJob<L>& job, std::array<std::uint8_t, kCommitRecordBytes>& record,
                           std::uint32_t& sequence) const noexcept {
    if (!job.started() || !job.done() || job.slot_ == running_) return {UpdateStatus::no_update};
    const ImageCheck& check = job.validator_.result();
    if (!check.ok()) return {UpdateStatus::invalid_image, hal::FlashStatus::ok, check.error, job.slot_};
    sequence = check.header.sequence;
    if (running_ >= 0 && !(check.header.sequence > running_sequence_)) {
      return {UpdateStatus::not_newer, hal::FlashStatus::ok, {}, job.slot_};
    }
    wire::encode(commit_record_for(check, kCommitMagic, running_ >= 0 ? kCommitFlagTrial : 0u),
                 std::span<std::uint8_t>(record));
    return {UpdateStatus::ok, hal::FlashStatus::ok, {}, job.slot_};
  }

  // Hot swap (pvg/app/guide_swap.hpp): the chain and params sections (robot, joint limits,
  // drives, controller parameters) of the running image and of the image in `slot` are
  // byte-identical, so only the guides differ. `running` and `next` are their headers as
  // validated. Reads 64 bytes at a time; false on any difference or read failure.
  bool same_robot(int slot, const Header& running, const Header& next) const noexcept {
    if (!booted_ || running_ < 0 || slot < 0 || slot > 1 || slot == running_) return false;
    for (const Section section : {Section::chain, Section::params}) {
      const SectionEntry& a = running.sections[static_cast<std::size_t>(section)];
      const SectionEntry& b = next.sections[static_cast<std::size_t>(section)];
      if (a.size != b.size) return false;
      std::array<std::uint8_t, 64> x{}, y{};
      for (std::uint32_t at = 0; at < a.size; at += 64) {
        const std::size_t n = a.size - at < 64 ? a.size - at : 64;
        if (flash_.read(slot_base(running_) + a.offset + at, std::span(x).first(n)) != hal::FlashStatus::ok ||
            flash_.read(slot_base(slot) + b.offset + at, std::span(y).first(n)) != hal::FlashStatus::ok) {
          return false;
        }
        if (x != y) return false;
      }
    }
    return true;
  }

  // Hot swap: makes `slot`, a trial an update committed while this image runs (newer, never
  // started), the running trial without a boot, writing its attempt mark as boot would before
  // loading it. From then confirm() confirms it, and a boot before that passes it over
  // (trial_failed) and runs the previous image. One 64-byte program and two reads.
  UpdateResult adopt_trial(int slot) noexcept {
    if (!booted_ || running_ < 0) return {UpdateStatus::not_booted};
    if (open_) return {UpdateStatus::busy};
    if (running_trial_) return {UpdateStatus::trial_pending};
    if (slot < 0 || slot > 1 || slot == running_) return {UpdateStatus::no_update};
    std::array<std::uint8_t, kCommitRecordBytes> bytes{}, attempt{};
    if (const auto f = flash_.read(commit_address(slot), bytes); f != hal::FlashStatus::ok) {
      return {UpdateStatus::flash_error, f, {}, slot};
    }
    if (const auto f = flash_.read(attempt_address(slot), attempt); f != hal::FlashStatus::ok) {
      return {UpdateStatus::flash_error, f, {}, slot};
    }
    CommitRecord rec;
    wire::decode(std::span<const std::uint8_t>(bytes), rec);
    if (rec.magic != kCommitMagic || rec.seal != kCommitSeal || (rec.flags & kCommitFlagTrial) == 0 || !erased(attempt)) {
      return {UpdateStatus::no_update, hal::FlashStatus::ok, {}, slot};
    }
    if (!(rec.sequence > running_sequence_)) return {UpdateStatus::not_newer, hal::FlashStatus::ok, {}, slot};
    if (!write_mark(slot, kAttemptMagic)) return {UpdateStatus::commit_failed, hal::FlashStatus::ok, {}, slot};
    running_ = slot;
    running_sequence_ = rec.sequence;
    running_trial_ = true;
    return {UpdateStatus::ok, hal::FlashStatus::ok, {}, slot};
  }

  // Drops an open update; the half-written slot stays uncommitted.
  void abort_update() noexcept { open_ = false; }

  // begin_update + write + finish_update for an image already in memory.
  UpdateResult install(std::span<const std::uint8_t> image) noexcept {
    if (image.size() > 0xFFFFFFFFu) return {UpdateStatus::bad_size};
    UpdateResult r = begin_update(static_cast<std::uint32_t>(image.size()));
    if (r.ok()) r = write(image);
    if (r.ok()) r = finish_update();
    open_ = false;
    return r;
  }

 private:
  std::uint32_t slot_bytes() const noexcept { return layout_.sector_count * flash_.geometry().sector_size_bytes; }
  std::uint32_t slot_base(int slot) const noexcept {
    return layout_.first_sector[static_cast<std::size_t>(slot)] * flash_.geometry().sector_size_bytes;
  }
  std::uint32_t commit_address(int slot) const noexcept { return slot_base(slot) + slot_bytes() - kCommitRecordBytes; }
  std::uint32_t attempt_address(int slot) const noexcept { return commit_address(slot) - kCommitRecordBytes; }
  std::uint32_t confirm_address(int slot) const noexcept { return attempt_address(slot) - kCommitRecordBytes; }
  std::uint32_t received() const noexcept { return programmed_ + staged_; }

  static CommitRecord commit_record_for(const ImageCheck& check, std::uint32_t magic, std::uint32_t flags) noexcept {
    CommitRecord rec;
    rec.magic = magic;
    rec.total_size = check.header.total_size;
    rec.sequence = check.header.sequence;
    rec.flags = flags;
    rec.image_sha256 = check.digest;
    return rec;
  }

  // A trial mark for the running image, built from its commit record (same image, same
  // size, sequence and hash).
  bool running_record(std::uint32_t magic, std::array<std::uint8_t, kCommitRecordBytes>& out) noexcept {
    return mark_for(running_, magic, out);
  }
  bool mark_for(int slot, std::uint32_t magic, std::array<std::uint8_t, kCommitRecordBytes>& out) noexcept {
    if (flash_.read(commit_address(slot), out) != hal::FlashStatus::ok) return false;
    CommitRecord rec;
    wire::decode(std::span<const std::uint8_t>(out), rec);
    rec.magic = magic;
    wire::encode(rec, std::span<std::uint8_t>(out));
    return true;
  }

  // Programs a trial mark in `slot` and reads it back.
  bool write_mark(int slot, std::uint32_t magic) noexcept {
    std::array<std::uint8_t, kCommitRecordBytes> record{};
    if (!mark_for(slot, magic, record)) return false;
    const std::uint32_t at = magic == kAttemptMagic ? attempt_address(slot) : confirm_address(slot);
    if (flash_.program(at, record) != hal::FlashStatus::ok) return false;
    std::array<std::uint8_t, kCommitRecordBytes> back{};
    return flash_.read(at, back) == hal::FlashStatus::ok && back == record;
  }

  bool erased(std::span<const std::uint8_t> bytes) const noexcept {
    const std::uint8_t e = flash_.geometry().erased_value;
    return std::all_of(bytes.begin(), bytes.end(), [e](std::uint8_t b) { return b == e; });
  }

  hal::FlashStatus program(std::span<const std::uint8_t> bytes) noexcept {
    const hal::FlashStatus s = flash_.program(slot_base(target_) + programmed_, bytes);
    if (s == hal::FlashStatus::ok) programmed_ += static_cast<std::uint32_t>(bytes.size());
    return s;
  }

  UpdateResult failed(hal::FlashStatus s) noexcept {
    open_ = false;
    return {UpdateStatus::flash_error, s, {}, target_};
  }

  // Commit record, then the image; loads into `out` when given. True when valid.
  template <typename Out>
  bool judge(int slot, SlotReport& report, Out* out) noexcept {
    report = {};
    if (slot < 0 || slot > 1 || !layout_ok()) {
      report.state = SlotState::unreadable;
      return false;
    }
    std::array<std::uint8_t, kCommitRecordBytes> raw{};
    if (const auto s = flash_.read(commit_address(slot), raw); s != hal::FlashStatus::ok) {
      report.state = SlotState::unreadable;
      report.flash = s;
      return false;
    }
    if (erased(raw)) {
      report.state = SlotState::empty;
      return false;
    }
    CommitRecord rec;
    wire::decode(std::span<const std::uint8_t>(raw), rec);
    if (rec.magic != kCommitMagic || rec.seal != kCommitSeal || (rec.flags & ~kCommitFlagTrial) != 0 ||
        !std::all_of(rec.reserved.begin(), rec.reserved.end(), [](std::uint8_t b) { return b == 0; })) {
      report.state = SlotState::uncommitted;
      return false;
    }
    const bool trial = (rec.flags & kCommitFlagTrial) != 0;
    // A permanent record may be one written before trials existed, whose image could
    // reach up to the commit record; a trial's image ends below its marks.
    const std::uint32_t room = trial ? capacity_bytes() : slot_bytes() - kCommitRecordBytes;
    const FlashSource source(flash_, slot_base(slot), room);
    const ImageCheck check = out != nullptr ? load_image<L>(source, *out, LengthRule::at_most, policy_)
                                            : check_image<L>(source, LengthRule::at_most, policy_);
    if (!check.ok()) {
      report.state = SlotState::invalid_image;
      report.image = check.error;
      return false;
    }
    std::array<std::uint8_t, kCommitRecordBytes> expected{};
    wire::encode(commit_record_for(check, kCommitMagic, rec.flags), std::span<std::uint8_t>(expected));
    if (expected != raw) {
      report.state = SlotState::commit_mismatch;
      return false;
    }
    report.sequence = check.header.sequence;
    report.state = SlotState::valid;
    return !trial || judge_trial(slot, check, report);
  }

  // A trial's marks: the confirm mark exactly as written makes it permanent; no attempt
  // mark (erased) leaves it pending; anything else in the attempt area (a whole or a
  // torn mark) means it was started, and without a confirm mark it failed.
  bool judge_trial(int slot, const ImageCheck& check, SlotReport& report) noexcept {
    std::array<std::uint8_t, kCommitRecordBytes> confirm{}, attempt{}, expected{};
    const auto c = flash_.read(confirm_address(slot), confirm);
    const auto a = c == hal::FlashStatus::ok ? flash_.read(attempt_address(slot), attempt) : c;
    if (a != hal::FlashStatus::ok) {
      report.state = SlotState::unreadable;
      report.flash = a;
      return false;
    }
    wire::encode(commit_record_for(check, kConfirmMagic, kCommitFlagTrial), std::span<std::uint8_t>(expected));
    if (confirm == expected) {
      report.trial = TrialState::permanent;
    } else if (erased(attempt)) {
      report.trial = TrialState::pending;
    } else {
      report.trial = TrialState::started;
      report.state = SlotState::trial_failed;
      return false;
    }
    return true;
  }

  hal::Flash& flash_;
  SlotLayout layout_;
  ImagePolicy policy_{};
  bool booted_ = false;
  int running_ = -1;
  std::uint32_t running_sequence_ = 0;
  bool running_trial_ = false;
  // The open update.
  bool open_ = false;
  int target_ = -1;
  std::uint32_t expected_ = 0;    // announced size [bytes]
  std::uint32_t programmed_ = 0;  // bytes programmed so far
  std::uint32_t staged_ = 0;      // bytes waiting in stage_ for a whole program unit
  std::array<std::uint8_t, kMaxProgramUnit> stage_{};
};

// Compiled once, in core/src/instances/image.cpp.
extern template class ImageSlots<DefaultLimits>;

}  // namespace pvg::image
