#pragma once
/// @file
/// The text of idl/saegt_msgs.idl, compiled in: the `omgidl` schema of every saegt topic (Foxglove
/// WebSocket advertisements, MCAP Schema records). One text holds every type; a schema names its
/// root type ("saegt::msg::SafeRegion").

namespace saegt::msg {
/// The IDL source the message types were generated from.
const char* idl_text();
}  // namespace saegt::msg
