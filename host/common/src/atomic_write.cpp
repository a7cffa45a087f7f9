#include "pvg/host/atomic_write.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

namespace pvg::host {
namespace {

constexpr std::string_view kTempSuffix = ".pvg-tmp";
constexpr std::string_view kJournalSuffix = ".pvg-journal";
constexpr std::string_view kJournalMagic = "pvg-journal 1\n";
// The target's name kept in a temporary's name: room for ".<pid>.<counter>.pvg-journal".
constexpr std::size_t kNameKept = NAME_MAX - 64;

std::atomic<unsigned long> g_counter{0};

std::string errno_text() { return std::strerror(errno); }

std::string folder_of(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

std::string name_of(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::string hidden_name(const std::string& path, const std::string& tail) {
  const std::string name = name_of(path);
  return (std::filesystem::path(folder_of(path)) / ("." + name.substr(0, kNameKept) + "." + tail)).string();
}

std::string temp_name(const std::string& path) {
  return hidden_name(path, std::to_string(::getpid()) + "." + std::to_string(g_counter++) + std::string(kTempSuffix));
}

std::string journal_name(const std::string& path) {
  return hidden_name(path, std::to_string(::getpid()) + std::string(kJournalSuffix));
}

bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

// The pid in ".<name>.<pid>[.<n>]<suffix>", if `entry` is named so.
std::optional<pid_t> writer_pid(std::string_view entry, std::string_view suffix, bool has_counter) {
  if (entry.empty() || entry[0] != '.' || !ends_with(entry, suffix)) return std::nullopt;
  std::string_view rest = entry.substr(0, entry.size() - suffix.size());
  const auto last_field = [&rest]() -> std::optional<std::string_view> {
    const std::size_t dot = rest.rfind('.');
    if (dot == std::string_view::npos || dot == 0) return std::nullopt;
    const std::string_view f = rest.substr(dot + 1);
    rest = rest.substr(0, dot);
    if (f.empty() || f.size() > 19 || f.find_first_not_of("0123456789") != std::string_view::npos) return std::nullopt;
    return f;
  };
  if (has_counter && !last_field()) return std::nullopt;
  const std::optional<std::string_view> pid = last_field();
  if (!pid) return std::nullopt;
  const long long v = std::stoll(std::string(*pid));
  if (v <= 0 || v > INT_MAX) return std::nullopt;
  return static_cast<pid_t>(v);
}

bool process_gone(pid_t pid) { return pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH; }

void sync_folder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

// Writes `bytes` to a new temporary beside `path`, flushed, with `mode` (created with it,
// so the bytes are never readable wider) or, for -1, the mode of the file it will replace.
// Returns "" and the temporary's name, or what failed.
std::string write_temporary(const std::string& path, std::string_view bytes, std::string& tmp, int mode = -1) {
  struct stat target {};
  const bool replaces = ::stat(path.c_str(), &target) == 0;
  if (replaces && S_ISDIR(target.st_mode)) return path + ": is a folder, not a file";
  tmp = temp_name(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode >= 0 ? static_cast<mode_t>(mode) : 0666);
  if (fd < 0) return path + ": cannot create a temporary file beside it: " + errno_text();
  const auto failed = [&](const std::string& what) {
    const std::string why = errno_text();
    ::close(fd);
    ::unlink(tmp.c_str());
    return path + ": " + what + ": " + why;
  };
  if (mode >= 0) {
    if (::fchmod(fd, static_cast<mode_t>(mode)) != 0) return failed("cannot set the file's mode");
  } else if (replaces && S_ISREG(target.st_mode) && ::fchmod(fd, target.st_mode & 07777) != 0) {
    return failed("cannot keep the mode of the file it replaces");
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return failed("write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return failed("flush failed");
  if (::close(fd) != 0) {
    const std::string why = errno_text();
    ::unlink(tmp.c_str());
    return path + ": flush failed: " + why;
  }
  return {};
}

// "<length>:<bytes>\n" per path, so any byte may be in a name.
void put_field(std::string& out, const std::string& s) { out += std::to_string(s.size()) + ":" + s + "\n"; }

bool get_field(std::string_view& in, std::string& s) {
  const std::size_t colon = in.find(':');
  if (colon == std::string_view::npos || colon == 0 || colon > 6) return false;
  std::size_t n = 0;
  for (const char c : in.substr(0, colon)) {
    if (c < '0' || c > '9') return false;
    n = n * 10 + static_cast<std::size_t>(c - '0');
  }
  if (in.size() < colon + 1 + n + 1 || in[colon + 1 + n] != '\n') return false;
  s = std::string(in.substr(colon + 1, n));
  in.remove_prefix(colon + 1 + n + 1);
  return true;
}

struct Rename {
  std::string from, to;
};

std::string journal_text(const std::vector<Rename>& renames) {
  std::string out(kJournalMagic);
  for (const Rename& r : renames) {
    put_field(out, r.from);
    put_field(out, r.to);
  }
  return out;
}

bool parse_journal(std::string_view text, std::vector<Rename>& renames) {
  if (text.substr(0, kJournalMagic.size()) != kJournalMagic) return false;
  text.remove_prefix(kJournalMagic.size());
  while (!text.empty()) {
    Rename r;
    if (!get_field(text, r.from) || !get_field(text, r.to)) return false;
    renames.push_back(std::move(r));
  }
  return true;
}

std::string roll_forward(const std::string& journal) {
  std::string text, error;
  if (!read_file(journal, text, error, 1 << 20)) return error;
  std::vector<Rename> renames;
  // A journal is renamed into place whole, so a damaged one was not written by pvg.
  if (!parse_journal(text, renames)) return journal + ": not a pvg journal; left alone";
  for (const Rename& r : renames) {
    if (::access(r.from.c_str(), F_OK) != 0) continue;  // renamed before the kill
    if (::rename(r.from.c_str(), r.to.c_str()) != 0) return r.to + ": cannot finish an interrupted write: " + errno_text();
    sync_folder(folder_of(r.to));
  }
  if (::unlink(journal.c_str()) != 0) return journal + ": cannot remove: " + errno_text();
  sync_folder(folder_of(journal));
  return {};
}

}  // namespace

std::string recover_interrupted_writes(const std::string& folder) {
  DIR* dir = ::opendir(folder.c_str());
  if (dir == nullptr) return {};  // nothing there to recover (or the write will say why)
  std::vector<std::string> journals, temporaries;
  while (const dirent* e = ::readdir(dir)) {
    const std::string_view name = e->d_name;
    if (const auto pid = writer_pid(name, kJournalSuffix, false); pid && process_gone(*pid)) {
      journals.push_back((std::filesystem::path(folder) / name).string());
    } else if (const auto tpid = writer_pid(name, kTempSuffix, true); tpid && process_gone(*tpid)) {
      temporaries.push_back((std::filesystem::path(folder) / name).string());
    }
  }
  ::closedir(dir);
  std::string problem;
  for (const std::string& j : journals) {
    if (std::string e = roll_forward(j); !e.empty() && problem.empty()) problem = e;
  }
  for (const std::string& t : temporaries) {
    if (::access(t.c_str(), F_OK) == 0 && ::unlink(t.c_str()) != 0 && problem.empty()) {
      problem = t + ": cannot remove a stale temporary: " + errno_text();
    }
  }
  return problem;
}

std::string write_files_atomically(std::span<const OutputFile> files,
                                   const std::function<void(std::size_t)>& at_step) {
  if (files.empty()) return {};
  std::vector<std::string> folders;
  for (const OutputFile& f : files) {
    const std::string folder = folder_of(f.path);
    if (std::find(folders.begin(), folders.end(), folder) == folders.end()) folders.push_back(folder);
  }
  for (const std::string& folder : folders) {
    if (std::string e = recover_interrupted_writes(folder); !e.empty()) return e;
  }
  std::vector<Rename> renames;
  const auto discard = [&renames] {
    for (const Rename& r : renames) ::unlink(r.from.c_str());
  };
  for (const OutputFile& f : files) {
    std::string tmp;
    if (std::string e = write_temporary(f.path, f.bytes, tmp, f.mode); !e.empty()) {
      discard();
      return e;
    }
    renames.push_back({tmp, f.path});
  }
  if (at_step) at_step(0);
  std::string journal;
  if (renames.size() > 1) {
    std::string journal_tmp;
    journal = journal_name(files.front().path);
    if (std::string e = write_temporary(journal, journal_text(renames), journal_tmp); !e.empty()) {
      discard();
      return e;
    }
    if (::rename(journal_tmp.c_str(), journal.c_str()) != 0) {
      const std::string why = errno_text();
      ::unlink(journal_tmp.c_str());
      discard();
      return journal + ": cannot write the journal: " + why;
    }
    sync_folder(folder_of(journal));
    if (at_step) at_step(1);
  }
  for (std::size_t i = 0; i < renames.size(); ++i) {
    if (::rename(renames[i].from.c_str(), renames[i].to.c_str()) != 0) {
      const std::string why = errno_text();
      if (i == 0) {
        discard();
        if (!journal.empty()) ::unlink(journal.c_str());
        return renames[i].to + ": cannot replace: " + why;
      }
      // Some are replaced already: leave the journal, so the next run can finish.
      return renames[i].to + ": cannot replace: " + why + " (the files before it are replaced; " + journal +
             " finishes the rest on the next run)";
    }
    if (at_step) at_step(2 + i);
  }
  for (const std::string& folder : folders) sync_folder(folder);
  if (!journal.empty()) {
    ::unlink(journal.c_str());
    sync_folder(folder_of(journal));
  }
  return {};
}

std::string write_file_atomically(const std::string& path, std::string_view bytes) {
  const OutputFile one[] = {{path, bytes}};
  return write_files_atomically(one);
}

}  // namespace pvg::host
