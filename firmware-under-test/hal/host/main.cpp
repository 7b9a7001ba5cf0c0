// hil-firmware: the firmware-under-test as its own process, its HAL backed by the virtual device.
#include "hil/firmware_host/hal_host.hpp"
#include "hil/transport/node.hpp"
#include "hil/transport/fork_server.hpp"

int main(int argc, char** argv) {
  hil::transport::serve_forks_if_asked(argc, argv);  // returns in each clone of a fork server
  const auto args = hil::transport::parse_node_args(argc, argv, "firmware");
  hil::transport::exit_with_parent(args.parent_pid);
  hil::transport::keep_large_buffers_on_heap();
  hil::transport::Context context;
  hil::firmware_host::attach(hil::transport::Link::connect(context, args.connect), args.name, &context);
  return hil::firmware_host::run_firmware();
}
