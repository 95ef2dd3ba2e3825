#include "instance.h"

#include <algorithm>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "isusim/fmu/archive.h"

namespace isusim::fmu {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// file:///p, file://localhost/p, file:/p -> /p, percent-decoded (RFC 8089).
std::string path_of_uri(const std::string& uri) {
  std::string rest;
  if (uri.rfind("file://localhost/", 0) == 0) {
    rest = uri.substr(16);
  } else if (uri.rfind("file:///", 0) == 0) {
    rest = uri.substr(7);
  } else if (uri.rfind("file:/", 0) == 0) {
    rest = uri.substr(5);
  } else {
    throw InputError(fmt::format("fmuResourceLocation \"{}\": not a file: URI", uri));
  }
  std::string out;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] == '%' && i + 2 < rest.size() && hex_value(rest[i + 1]) >= 0 && hex_value(rest[i + 2]) >= 0) {
      out += static_cast<char>(hex_value(rest[i + 1]) * 16 + hex_value(rest[i + 2]));
      i += 2;
    } else {
      out += rest[i];
    }
  }
  return out;
}

}  // namespace

std::string read_resource_config(const std::string& resources, bool is_uri) {
  std::string dir = is_uri ? path_of_uri(resources) : resources;
  if (!dir.empty() && dir.back() != '/') dir += '/';
  const std::string path = dir + std::string(kResourceConfig);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read the FMU's configuration {}", path));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Slave* make_slave(const std::string& resources, bool is_uri, const char* token) {
  const std::string toml = read_resource_config(resources, is_uri);
  const std::string expected = instantiation_token(toml);
  if (!token || expected != token) {
    throw InputError(fmt::format("the instantiation token {} does not match the FMU's configuration ({})",
                                 token ? token : "(none)", expected));
  }
  return new Slave(toml, "resources/config.toml");
}

void save_state(const Slave& slave, void** state) {
  if (!state) throw InputError("the FMU state pointer is NULL");
  if (*state) {
    *static_cast<SlaveState*>(*state) = slave.state();
  } else {
    *state = new SlaveState(slave.state());
  }
}

void restore_state(Slave& slave, const void* state) {
  if (!state) throw InputError("the FMU state is NULL");
  slave.set_state(*static_cast<const SlaveState*>(state));
}

void free_state(void** state) {
  if (!state) return;
  delete static_cast<SlaveState*>(*state);
  *state = nullptr;
}

void serialized_state_size(const void* state, std::size_t* size) {
  if (!state || !size) throw InputError("the FMU state or the size is NULL");
  *size = serialize(*static_cast<const SlaveState*>(state)).size();
}

void serialize_state(const void* state, void* bytes, std::size_t size) {
  if (!state || !bytes) throw InputError("the FMU state or the serialized state is NULL");
  const auto b = serialize(*static_cast<const SlaveState*>(state));
  if (size < b.size()) throw InputError(fmt::format("{} bytes given, {} needed", size, b.size()));
  std::copy(b.begin(), b.end(), static_cast<std::uint8_t*>(bytes));
}

void deserialize_state(const void* bytes, std::size_t size, void** state) {
  if (!bytes || !state) throw InputError("the serialized state or the FMU state pointer is NULL");
  SlaveState s = deserialize(static_cast<const std::uint8_t*>(bytes), size);
  if (*state) {
    *static_cast<SlaveState*>(*state) = std::move(s);
  } else {
    *state = new SlaveState(std::move(s));
  }
}

}  // namespace isusim::fmu
