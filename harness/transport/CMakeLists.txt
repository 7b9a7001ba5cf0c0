# hil_transport
