// What the FMI 3.0 and 2.0 C functions share (src/fmu/fmi3.cpp, fmi2.cpp):
// an instance around the C++ Slave with its logger, the reading of the
// archive's resources, and the guard that keeps every exception on this side
// of the C boundary (logged, then returned as the version's Error status).
#pragma once

#include <exception>
#include <functional>
#include <new>
#include <string>

#include "isusim/core/error.h"
#include "isusim/fmu/slave.h"

namespace isusim::fmu {

/// The severities the two versions share (their status codes 0, 1, 3).
enum class Severity { ok = 0, warning = 1, error = 3 };

struct Instance {
  std::string name;
  /// (severity, category, message) to the importer's logger.
  std::function<void(Severity, const char*, const std::string&)> log;
  bool logging_on = false;
  Slave* slave = nullptr;  ///< owned (deleted with the instance)
  double start_time_s = 0;
  bool terminated_by_error = false;

  Instance() = default;
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  ~Instance() { delete slave; }

  void error(const std::string& message) const {
    if (log) log(Severity::error, "logStatusError", message);
  }
  void warning(const std::string& message) const {
    if (log) log(Severity::warning, "logStatusWarning", message);
  }
};

/// Reads resources/config.toml from the resources folder (a path; a
/// "file:" URI is decoded). @throws InputError if it cannot be read.
std::string read_resource_config(const std::string& resources, bool is_uri);

/// The slave for the archive's configuration, checked against the token of
/// its modelDescription.xml. @throws InputError.
Slave* make_slave(const std::string& resources, bool is_uri, const char* token);

// The FMU state behind an FMI state pointer (a heap SlaveState).
/// *state = the slave's state (a new one if *state is NULL). @throws InputError if state is NULL.
void save_state(const Slave& slave, void** state);
/// @throws InputError if state is NULL or the slave refuses it.
void restore_state(Slave& slave, const void* state);
void free_state(void** state);
/// @throws InputError if state or size is NULL.
void serialized_state_size(const void* state, std::size_t* size);
/// @throws InputError for NULL pointers or too small a buffer.
void serialize_state(const void* state, void* bytes, std::size_t size);
/// *state = the state in the bytes (a new one if *state is NULL). @throws InputError.
void deserialize_state(const void* bytes, std::size_t size, void** state);

/// Runs f; an exception is logged on `inst` naming the function and becomes
/// Severity::error. f returns the severity of its success.
template <class F>
Severity guarded(const Instance* inst, const char* function, F&& f) noexcept {
  try {
    return f();
  } catch (const InputError& e) {
    if (inst) inst->error(std::string(function) + ": " + e.what());
  } catch (const NumericalError& e) {
    if (inst) inst->error(std::string(function) + ": the integration failed: " + e.what());
  } catch (const std::bad_alloc&) {
    if (inst) inst->error(std::string(function) + ": out of memory");
  } catch (const std::exception& e) {
    if (inst) inst->error(std::string(function) + ": " + e.what());
  } catch (...) {
    if (inst) inst->error(std::string(function) + ": an unknown error");
  }
  return Severity::error;
}

}  // namespace isusim::fmu
