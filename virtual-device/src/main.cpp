// hil-device: the virtual device as its own process. Started by `hil run`.
#include "hil/device/device_node.hpp"
#include "hil/transport/fork_server.hpp"

int main(int argc, char** argv) {
  hil::transport::serve_forks_if_asked(argc, argv);  // returns in each clone of a fork server
  const auto args = hil::transport::parse_node_args(argc, argv, "device");
  hil::transport::exit_with_parent(args.parent_pid);
  hil::transport::keep_large_buffers_on_heap();
  hil::transport::Context context;
  auto link = hil::transport::Link::connect(context, args.connect);
  hil::device::DeviceNode node(&context);
  return hil::transport::serve(link, {hil::v1::NODE_KIND_DEVICE, args.name}, node, &context);
}
