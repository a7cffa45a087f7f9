// The plots of `pvg experiment paper`, drawn by gnuplot (Debian gnuplot-nox) from the data
// files the experiment wrote into the same folder: one .gp script per figure is kept
// next to its PNG, so a plot can be redrawn or restyled without running anything else.
#pragma once

#include <string>

namespace pvg::host {

// Writes fig6.gp … fig10.gp into `dir` and runs gnuplot on each; returns "" or what
// failed (gnuplot missing, or which script it refused). `use_case_block`: episodes per
// block of VI-C (Fig. 9 marks the blocks).
std::string write_paper_plots(const std::string& dir, int use_case_block);

}  // namespace pvg::host
