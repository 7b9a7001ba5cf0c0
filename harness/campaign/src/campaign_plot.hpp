// How a campaign's reports write a plot (private to hil_campaign).
#pragma once

#include <filesystem>
#include <functional>

namespace hil::harness {

// An SVG plot drawn by `draw` and its PNG copy (when rsvg-convert is installed), each staged and renamed.
// The tables are the report: a PNG that cannot be made is said on stderr, not fatal.
void write_plot(const std::filesystem::path& svg, const std::function<void(const std::filesystem::path&)>& draw);

}  // namespace hil::harness
