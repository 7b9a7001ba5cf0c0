// hil: the harness's command line. One file per subcommand (commands.hpp); this file parses, dispatches
// and maps what went wrong to the exit codes.
#include <iostream>
#include <vector>

#include "commands.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"
#include "hil/transport/node.hpp"

namespace hil::cli {

std::filesystem::path profiles_or_default(const std::string& dir) {
  return dir.empty() ? hil::harness::default_profiles_dir() : std::filesystem::path(dir);
}

}  // namespace hil::cli

namespace {

// Runs a command's body and maps what went wrong to the exit codes, with the message on stderr.
int with_exit_codes(const std::function<int()>& body) {
  using namespace hil::cli;
  try {
    return body();
  } catch (const hil::harness::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const hil::harness::UsageError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitOtherError;
  }
}

}  // namespace

int main(int argc, char** argv) {
  hil::transport::keep_large_buffers_on_heap();
  CLI::App app{"hil: hardware-in-the-loop harness of the wearable inertial unit"};
  app.require_subcommand(1);

  CLI::App* radio = hil::cli::add_radio_command(app);
  const std::vector<hil::cli::Command> commands = {
      hil::cli::add_run_command(app),      hil::cli::add_characterize_command(app),
      hil::cli::add_calibrate_command(app), hil::cli::add_campaign_command(app),
      hil::cli::add_merge_command(app),     hil::cli::add_campaign_worker_command(app),
      hil::cli::add_radio_decode_command(*radio),
      hil::cli::add_test_command(app),      hil::cli::add_diff_command(app),
      hil::cli::add_radio_replay_command(*radio),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : hil::cli::kExitBadInput;
  }
  for (const auto& command : commands) {
    if (command.parser->parsed()) return with_exit_codes(command.run);
  }
  return hil::cli::kExitBadInput;  // unreachable: CLI11 requires one subcommand
}
