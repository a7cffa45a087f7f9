// Writes a whole file or nothing: the bytes go to a temporary file beside the target,
// are flushed to disk, take the mode of the file they replace, and replace it by
// rename. A failed write leaves the previous file whole.
//
// Several files of one result (`pvg train -o a.json -o a.img` and its report) are
// written as one: every temporary is written and flushed first, then a journal naming
// them, then the renames, in the order given. A run killed before the journal exists
// leaves only temporaries (the old files stay, all of them); one killed after leaves
// the journal, and the next pvg run that writes into that folder finishes the renames
// (all the new files). Temporaries of a killed run are removed by that next run.
//
// Temporaries are hidden files named after the target (cut so the name stays within
// NAME_MAX), the writing process and a counter: ".guides.json.4711.0.pvg-tmp"; the
// journal is ".guides.json.4711.pvg-journal".
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "pvg/host/read_file.hpp"

namespace pvg::host {

// Returns an empty string on success, otherwise what failed and where.
std::string write_file_atomically(const std::string& path, std::string_view bytes);

struct OutputFile {
  std::string path;
  std::string_view bytes;
  int mode = -1;  // the file's mode (e.g. 0600 for a private key); -1: the replaced file's, or the default
};

// All of `files` or none of them (see above). `at_step`, for tests, is called at each
// step: 0 every temporary is written, 1 the journal is, 1 + k the k-th rename is done.
std::string write_files_atomically(std::span<const OutputFile> files,
                                   const std::function<void(std::size_t step)>& at_step = {});

// Finishes what a killed pvg left in `folder`: completes the renames of every journal
// whose process is gone, then deletes the temporaries of processes that are gone.
// Returns "" or what could not be done. write_file(s)_atomically call it themselves.
std::string recover_interrupted_writes(const std::string& folder);

}  // namespace pvg::host
