// Scenario and device-profile files (YAML). Every error names the file, the line and the field.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hil/radio/downlink.hpp"
#include "hil/radio/radio_channel.hpp"
#include "hil/rig/vicon.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::harness {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::filesystem::path& file, int line, const std::string& field, const std::string& message);
  const std::string& field() const { return field_; }
  int line() const { return line_; }

 private:
  std::string field_;
  int line_;
};

// The firmware's side of a scenario: its NVM image, the thermal zeroing and the downlink commands.
struct FirmwareScenario {
  enum class Nvm { profile, corrupt, missing, file };
  Nvm nvm = Nvm::profile;             // profile: calibration and thermal table from the device profile
  std::filesystem::path nvm_file;     // Nvm::file
  // Off by default: the profile's table is indexed by the true temperature, so an uncalibrated LM335
  // (±1 °C in the paper profile) would make it mis-correct by up to 4.5 deg/s; the oven calibration's
  // table, indexed by the unit's own reading, is the one to run with. false: a table of zero offsets.
  bool thermal_zeroing = false;
  double battery_v = 0;               // 0: the board reports no battery measurement
  std::vector<ScheduledCommand> commands;  // in time order
  RetransmissionPolicy retransmission;     // the `downlink:` section
};

// One fault of the `faults:` list (docs/fault-injection.md). The node faults (`node_crash`, `node_hang`)
// are the harness's supervision tests: `node` names the node and `fault` is unused.
struct ScenarioFault {
  std::string kind;        // as written: "sensor_stuck_at", "node_crash"
  hil::v1::Fault fault;    // its id is its index in Scenario::faults; offset -1 when drawn ("random")
  std::string node;        // node faults only: "rig", "device" or "firmware"
  int line = 0;            // the entry's line in the scenario file; 0 when given on a command line
  // The line of each field of the entry as written ("target" -> 14), for errors found after loading
  // (a node's FaultRejected); empty for a command line's fault.
  std::map<std::string, int> field_lines;
};

// A file a scenario reads, with the field that named it ("scenario", "device.profile", ...).
struct InputFile {
  std::string field;
  std::filesystem::path path;
};

struct Scenario {
  std::filesystem::path file;
  std::string name;
  double duration_s = 0;
  uint64_t seed = 0;
  int64_t quantum_ns = 250'000'000;    // lockstep quantum (docs/protocol.md)
  double truth_rate_hz = 1000;         // rate of truth.csv
  hil::v1::RigConfig rig;
  std::filesystem::path profile_file;
  hil::v1::DeviceProfile profile;
  // The PC side's reconstruction (docs/reconstruction.md): a calibration file from `hil calibrate`
  // (empty: the nominal conversion only) and the interpolation of ω and a′ between samples.
  std::filesystem::path calibration_file;
  std::string interpolation = "cubic_spline";
  bool displacement_candidates = false;        // reconstruction.displacement_candidates (docs/reproduction.md)
  std::filesystem::path board_layout_file;     // device.board_layout, applied to the profile's channels
  std::filesystem::path recorded_file;         // motion.file of a recorded motion, its samples in rig.law
  std::optional<hil::rig::ViconOptions> vicon; // output.vicon: write vicon.csv beside truth.csv
  bool record_rig_frames = false;              // output.rig_frames: the rig's frames in rig_frames.bin
  FirmwareScenario firmware;
  // An `expect:` block is present; the regression layer reads and checks it (load_expectations).
  bool has_expectations = false;
  RadioChannelConfig radio_channel;            // radio: (defaults: the profile's radio.channel)
  std::vector<ScenarioFault> faults;           // faults: in the file's order, then --fault ones
  // Every file above that the loader or a run reads, in reading order: what a campaign fingerprints.
  // A new file field must be recorded here too (load_scenario's `input`).
  std::vector<InputFile> input_files;
};

// A bad command-line value (exit 2); the message starts with the option ("--duration: must be in ...").
class OptionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Command-line replacements of a scenario's run fields, as typed: checked by the file's own rules (the
// same ranges, the same messages), with the option named instead of file:line:field.
struct RunOverrides {
  std::optional<std::string> seed;        // --seed
  std::optional<std::string> duration_s;  // --duration
  std::optional<std::string> quantum_ms;  // --quantum-ms
};

// A seed as typed on a command line: a decimal integer in [0, 2^64 - 1]; throws OptionError naming `option`.
uint64_t parse_seed_option(const std::string& option, const std::string& text);

// Where named profiles live: <directory of the executables>/../share/hil/profiles.
std::filesystem::path default_profiles_dir();

hil::v1::DeviceProfile load_profile(const std::filesystem::path& file);
// `profile:` is a name (looked up in profiles_dir) or a path relative to the scenario file.
// `seed_override` replaces the file's seed before anything is drawn from it (a locomotion subject, VICON).
Scenario load_scenario(const std::filesystem::path& file, const std::filesystem::path& profiles_dir,
                       std::optional<uint64_t> seed_override = std::nullopt);
// The same with the command line's overrides, checked as the file's fields are (OptionError if not).
Scenario load_scenario(const std::filesystem::path& file, const std::filesystem::path& profiles_dir,
                       const RunOverrides& overrides);

}  // namespace hil::harness
