#include "fdcosim/protocol/wire_types.hpp"

namespace fdcosim::protocol {

std::size_t element_size(DType dtype) {
  switch (dtype) {
    case DType::float64: return sizeof(double);
    case DType::int64: return sizeof(std::int64_t);
    case DType::text: return 1;
  }
  return 0;
}

std::string to_string(Role role) {
  switch (role) {
    case Role::coupler: return "coupler";
    case Role::fe: return "fe";
    case Role::dem: return "dem";
  }
  return "role#" + std::to_string(static_cast<int>(role));
}

std::string to_string(MessageType type) {
  switch (type) {
    case MessageType::hello: return "hello";
    case MessageType::start: return "start";
    case MessageType::positions: return "positions";
    case MessageType::forces: return "forces";
    case MessageType::timestep_update: return "timestep_update";
    case MessageType::error: return "error";
    case MessageType::stop: return "stop";
    case MessageType::ping: return "ping";
    case MessageType::pong: return "pong";
    case MessageType::done: return "done";
    case MessageType::checkpoint: return "checkpoint";
    case MessageType::checkpoint_written: return "checkpoint_written";
  }
  return "type#" + std::to_string(static_cast<int>(type));
}

std::string to_string(DType dtype) {
  switch (dtype) {
    case DType::float64: return "float64";
    case DType::int64: return "int64";
    case DType::text: return "text";
  }
  return "dtype#" + std::to_string(static_cast<int>(dtype));
}

std::optional<Role> parse_role(const std::string& name) {
  if (name == "fe") return Role::fe;
  if (name == "dem") return Role::dem;
  if (name == "coupler") return Role::coupler;
  return std::nullopt;
}

bool is_known_role(std::uint8_t raw) { return raw <= 2; }
bool is_known_message_type(std::uint16_t raw) { return raw >= 1 && raw <= 12; }
bool is_known_dtype(std::uint8_t raw) { return raw >= 1 && raw <= 3; }

}  // namespace fdcosim::protocol
