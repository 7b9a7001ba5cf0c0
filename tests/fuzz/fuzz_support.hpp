// Shared by the fuzz targets (tests/fuzz/, docs/testing.md "Fuzzing"): what counts as an expected
// rejection of bad input, and a private scratch folder for targets whose parser reads a file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace hil_fuzz {

// A failed expectation of a target: print what and abort, so libFuzzer (or the replay main) reports
// the input as a crash.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz target: %s\n", what.c_str());
  std::abort();
}

#define HIL_FUZZ_CHECK(expr, what)                                                            \
  do {                                                                                         \
    if (!(expr)) ::hil_fuzz::fail(std::string(__FILE__ ":") + std::to_string(__LINE__) +       \
                                  ": " #expr ": " + (what));                                   \
  } while (0)

// Runs a loader on one input. A rejection is expected if it is a std::runtime_error (ConfigError
// included) or std::invalid_argument whose message is not empty; any other exception escapes, which
// ends the process (std::terminate) and makes libFuzzer report the input.
template <typename Load>
void expect_clean_rejection(Load&& load) {
  try {
    load();
  } catch (const std::runtime_error& e) {
    HIL_FUZZ_CHECK(e.what()[0] != '\0', "a runtime_error without a message");
  } catch (const std::invalid_argument& e) {
    HIL_FUZZ_CHECK(e.what()[0] != '\0', "an invalid_argument without a message");
  }
}

// A folder of this process's own under the system temp dir, removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "hil-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) fail("cannot create a scratch folder under " + pattern);
    std::atexit([] { std::error_code ec; std::filesystem::remove_all(scratch_dir(), ec); });
    return std::filesystem::path(pattern);
  }();
  return dir;
}

// Symbolic links in `to` to every regular file of `from`, so that relative references of the input
// (a scenario naming its profile by path, a campaign naming its scenarios) resolve to real files.
inline void link_files(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::filesystem::create_directories(to);
  for (const auto& entry : std::filesystem::directory_iterator(from)) {
    if (!entry.is_regular_file()) continue;
    std::error_code ec;
    std::filesystem::create_symlink(entry.path(), to / entry.path().filename(), ec);
    if (ec && ec != std::errc::file_exists) fail("cannot link " + entry.path().string() + ": " + ec.message());
  }
}

inline void write_bytes(const std::filesystem::path& file, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) fail("cannot write " + file.string());
}

}  // namespace hil_fuzz
