#include "hil/regression/golden.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>

#include "hil/report/file_io.hpp"
#include "hil/report/sha256.hpp"

namespace hil::harness {
namespace {

// A record as the text that is hashed: time, sequence and every value, each as its shortest exact form.
std::string canonical(const StreamRecord& r) {
  std::string text;
  char buffer[40];
  auto add = [&](double x) {
    std::snprintf(buffer, sizeof buffer, "%.17g,", x);
    text += buffer;
  };
  add(r.t_s);
  add(static_cast<double>(r.sequence));
  for (double v : r.values) add(v);
  text += "\n";
  return text;
}

}  // namespace

nlohmann::json golden_of_run(const std::filesystem::path& run_dir, const nlohmann::json& summary) {
  nlohmann::json streams = nlohmann::json::object();
  for (const Stream& s : read_run_streams(run_dir)) {
    // Device second k holds the records with k <= t < k + 1 (a pose row before 0 s counts in second 0).
    std::vector<std::unique_ptr<Sha256>> seconds;  // Sha256 holds an OpenSSL context: not movable
    Sha256 whole;
    for (const auto& r : s.records) {
      const size_t k = r.t_s > 0 ? static_cast<size_t>(std::floor(r.t_s)) : 0;
      while (seconds.size() <= k) seconds.push_back(std::make_unique<Sha256>());
      const std::string text = canonical(r);
      seconds[k]->update(text);
      whole.update(text);
    }
    nlohmann::json hashes = nlohmann::json::array();
    for (auto& h : seconds) hashes.push_back(h->hex().substr(0, 16));
    std::string sha = whole.hex();
    if (s.name == "radio") {
      Sha256 bytes;
      if (std::filesystem::exists(run_dir / "radio.bin")) bytes.update(read_file(run_dir / "radio.bin"));
      sha = bytes.hex();
    }
    streams[s.name] = {{"records", s.records.size()}, {"sha256", sha}, {"seconds", hashes}};
  }
  return {{"format", "hil-golden 1"},
          {"scenario", summary.value("scenario", "")},
          {"scenario_file", summary.value("scenario_file", "")},
          {"seed", summary.value("seed", nlohmann::json(0))},
          {"device_time_s", summary.value("device_time_s", 0.0)},
          {"streams", streams}};
}

nlohmann::json compare_with_golden(const nlohmann::json& golden, const nlohmann::json& run) {
  nlohmann::json out = {{"matches", true}, {"streams", nlohmann::json::object()}};
  double first_second = INFINITY;
  for (const auto& [name, g] : golden.at("streams").items()) {
    const nlohmann::json r = run["streams"].value(name, nlohmann::json::object());
    const auto gs = g.value("seconds", nlohmann::json::array()), rs = r.value("seconds", nlohmann::json::array());
    nlohmann::json s = {{"records_golden", g.value("records", 0)}, {"records_run", r.value("records", 0)}};
    size_t differing = 0;
    std::optional<size_t> first;
    for (size_t k = 0; k < std::max(gs.size(), rs.size()); ++k) {
      if (k < gs.size() && k < rs.size() && gs[k] == rs[k]) continue;
      ++differing;
      if (!first) first = k;
    }
    const bool matches = differing == 0 && g.value("sha256", "") == r.value("sha256", "");
    s["matches"] = matches;
    s["seconds_differing"] = differing;
    if (first) {
      s["first_differing_second"] = *first;
      if (static_cast<double>(*first) < first_second) {
        first_second = static_cast<double>(*first);
        out["first"] = "stream " + name + " from device second " + std::to_string(*first);
      }
    }
    if (!matches) out["matches"] = false;
    out["streams"][name] = s;
  }
  return out;
}

std::filesystem::path golden_file(const std::filesystem::path& dir, const std::string& scenario) {
  return dir / (scenario + ".json");
}

std::string format_golden_comparison(const nlohmann::json& comparison, const std::filesystem::path& file) {
  std::ostringstream out;
  if (comparison.value("matches", false)) {
    out << "golden: every stream matches " << file.string() << "\n";
    return out.str();
  }
  out << "golden: differs from " << file.string() << ": first in " << comparison.value("first", std::string("a stream's hash"))
      << " (hil diff against a run of the golden's firmware shows the packet)\n";
  for (const auto& [name, s] : comparison["streams"].items()) {
    out << "  " << name << ": ";
    if (s.value("matches", false)) {
      out << "same\n";
      continue;
    }
    out << s.value("seconds_differing", 0) << " device seconds differ";
    if (s.contains("first_differing_second")) out << ", from second " << s["first_differing_second"].get<size_t>();
    out << "; records " << s.value("records_golden", 0) << " in the golden, " << s.value("records_run", 0) << " in this run\n";
  }
  return out.str();
}

}  // namespace hil::harness
