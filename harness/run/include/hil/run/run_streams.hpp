// A run folder's outputs as streams of records in virtual time: what `hil diff`, the golden runs and the
// fault outcomes (hil/faults/outcome.hpp) read a run by.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hil::harness {

struct StreamRecord {
  double t_s = 0;             // virtual time of the record
  int64_t sequence = -1;      // the radio packet's sequence number; -1 for records not from a packet
  std::vector<double> values; // one per field (radio: the packet's bytes)
};

struct Stream {
  std::string name;
  std::vector<std::string> fields;  // empty: the values are bytes, named "byte[i]"
  std::vector<StreamRecord> records;
  std::string field_name(size_t i) const { return i < fields.size() ? fields[i] : "byte[" + std::to_string(i) + "]"; }
};

// The streams of a run folder, in this order: radio (every CRC-valid packet's bytes, from radio.bin),
// scans (the packet's scan period and the 7 codes of every scan of the sample packets), status (the status packets' fields), acks
// (acknowledgements), truth (truth.csv), pose (pose.csv). A file the run did not write gives an empty
// stream; a malformed one throws std::runtime_error naming the file and line.
std::vector<Stream> read_run_streams(const std::filesystem::path& run_dir);

// Which files read_run_streams reads: a reader that needs only some streams skips the others' files
// (truth.csv is a run's largest), and gets those streams empty.
struct RunStreamFiles {
  bool radio = true;    // radio.bin: the radio, scans, status and acks streams
  bool packets = true;  // with radio: the radio and scans streams too (every packet's bytes, every scan)
  bool truth = true;  // truth.csv
  bool pose = true;   // pose.csv
};
std::vector<Stream> read_run_streams(const std::filesystem::path& run_dir, const RunStreamFiles& files);

// A CSV file the harness wrote (a header, then numbers; an empty field is a missing value) into `stream`:
// every column a field, the first the virtual time. A missing file leaves it empty; a malformed one
// throws std::runtime_error naming the file and line.
void read_csv_stream(const std::filesystem::path& file, Stream& stream);

}  // namespace hil::harness
