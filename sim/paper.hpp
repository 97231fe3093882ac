#pragma once
#include <string>

namespace dsr {

/// The ramp duration our --paper table uses: the paper does not state it.
inline constexpr double kPaperTableRampTime = 0.25;

/// The Markdown table of the paper's values beside ours, both laws, grid:5x5.
std::string PaperTable();

}  // namespace dsr
