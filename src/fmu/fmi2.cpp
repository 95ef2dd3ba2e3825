// The FMI 2.0 co-simulation functions of the isusim FMU (declared in
// include/isusim/fmu/fmi_functions.h; behaviour in docs/fmu.md).
#include <fmt/format.h>

#include "instance.h"
#include "isusim/fmu/fmi_functions.h"

using isusim::InputError;
using isusim::fmu::Instance;
using isusim::fmu::Severity;
using isusim::fmu::guarded;

namespace {

Instance* as_instance(fmi2Component c) { return static_cast<Instance*>(c); }

fmi2Status status_of(Severity s) { return static_cast<fmi2Status>(static_cast<int>(s)); }

template <class F>
fmi2Status call(fmi2Component c, const char* function, F&& f) {
  Instance* inst = as_instance(c);
  if (!inst) return fmi2Error;
  return status_of(guarded(inst, function, [&] {
    f(*inst);
    return Severity::ok;
  }));
}

fmi2Status refuse(fmi2Component c, const char* function) {
  if (Instance* inst = as_instance(c)) inst->error(fmt::format("{}: not available in this co-simulation FMU", function));
  return fmi2Error;
}

fmi2Status no_variables(fmi2Component c, const char* function, size_t n, const char* type) {
  if (n == 0) return fmi2OK;
  if (Instance* inst = as_instance(c)) inst->error(fmt::format("{}: the FMU has no {} variables", function, type));
  return fmi2Error;
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return "default"; }
const char* fmi2GetVersion(void) { return "2.0"; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t, const fmi2String[]) {
  return call(c, "fmi2SetDebugLogging", [&](Instance& inst) { inst.logging_on = loggingOn != 0; });
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions* functions, fmi2Boolean,
                              fmi2Boolean loggingOn) {
  Instance* inst = nullptr;
  try {
    inst = new Instance;
    inst->name = instanceName ? instanceName : "isusim";
    inst->logging_on = loggingOn != 0;
    if (functions && functions->logger) {
      const fmi2CallbackLogger logger = functions->logger;
      const fmi2ComponentEnvironment env = functions->componentEnvironment;
      const std::string name = inst->name;
      inst->log = [logger, env, name](Severity s, const char* category, const std::string& message) {
        // The logger formats like printf: the message goes in as an argument.
        logger(env, name.c_str(), status_of(s), category, "%s", message.c_str());
      };
    }
  } catch (...) {
    delete inst;
    return nullptr;
  }
  const Severity s = guarded(inst, "fmi2Instantiate", [&] {
    if (fmuType != fmi2CoSimulation) throw InputError("isusim is a co-simulation FMU (no Model Exchange)");
    if (!fmuResourceLocation) throw InputError("no fmuResourceLocation: the FMU reads its configuration from resources/");
    inst->slave = isusim::fmu::make_slave(fmuResourceLocation, true, fmuGUID);
    return Severity::ok;
  });
  if (s != Severity::ok) {
    delete inst;
    return nullptr;
  }
  return inst;
}

void fmi2FreeInstance(fmi2Component c) { delete as_instance(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real startTime, fmi2Boolean, fmi2Real) {
  return call(c, "fmi2SetupExperiment", [&](Instance& inst) { inst.start_time_s = startTime; });
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return call(c, "fmi2EnterInitializationMode",
              [&](Instance& inst) { inst.slave->enter_initialization(inst.start_time_s); });
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return call(c, "fmi2ExitInitializationMode", [&](Instance& inst) { inst.slave->exit_initialization(); });
}

fmi2Status fmi2Terminate(fmi2Component c) {
  return call(c, "fmi2Terminate", [&](Instance& inst) { inst.slave->terminate(); });
}

fmi2Status fmi2Reset(fmi2Component c) {
  return call(c, "fmi2Reset", [&](Instance& inst) { inst.slave->reset(); });
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  return call(c, "fmi2GetReal", [&](Instance& inst) {
    for (size_t i = 0; i < nvr; ++i) value[i] = inst.slave->get_float64(vr[i]);
  });
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
  return call(c, "fmi2GetInteger", [&](Instance& inst) {
    for (size_t i = 0; i < nvr; ++i) value[i] = inst.slave->get_int32(vr[i]);
  });
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference[], size_t nvr, fmi2Boolean[]) {
  return no_variables(c, "fmi2GetBoolean", nvr, "Boolean");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[], size_t nvr, fmi2String[]) {
  return no_variables(c, "fmi2GetString", nvr, "String");
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
  return call(c, "fmi2SetReal", [&](Instance& inst) {
    for (size_t i = 0; i < nvr; ++i) inst.slave->set_float64(vr[i], value[i]);
  });
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
  return call(c, "fmi2SetInteger", [&](Instance& inst) {
    for (size_t i = 0; i < nvr; ++i) inst.slave->set_int32(vr[i], value[i]);
  });
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference[], size_t nvr, const fmi2Boolean[]) {
  return no_variables(c, "fmi2SetBoolean", nvr, "Boolean");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[], size_t nvr, const fmi2String[]) {
  return no_variables(c, "fmi2SetString", nvr, "String");
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
  return call(c, "fmi2GetFMUstate", [&](Instance& inst) { isusim::fmu::save_state(*inst.slave, FMUstate); });
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
  return call(c, "fmi2SetFMUstate", [&](Instance& inst) { isusim::fmu::restore_state(*inst.slave, FMUstate); });
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
  return call(c, "fmi2FreeFMUstate", [&](Instance&) { isusim::fmu::free_state(FMUstate); });
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t* size) {
  return call(c, "fmi2SerializedFMUstateSize", [&](Instance&) { isusim::fmu::serialized_state_size(FMUstate, size); });
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
  return call(c, "fmi2SerializeFMUstate",
              [&](Instance&) { isusim::fmu::serialize_state(FMUstate, serializedState, size); });
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate* FMUstate) {
  return call(c, "fmi2DeSerializeFMUstate",
              [&](Instance&) { isusim::fmu::deserialize_state(serializedState, size, FMUstate); });
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t,
                                        const fmi2ValueReference[], size_t, const fmi2Real[], fmi2Real[]) {
  return refuse(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2EnterEventMode(fmi2Component c) { return refuse(c, "fmi2EnterEventMode"); }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo*) { return refuse(c, "fmi2NewDiscreteStates"); }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return refuse(c, "fmi2EnterContinuousTimeMode"); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean, fmi2Boolean*, fmi2Boolean*) {
  return refuse(c, "fmi2CompletedIntegratorStep");
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real) { return refuse(c, "fmi2SetTime"); }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real[], size_t) {
  return refuse(c, "fmi2SetContinuousStates");
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real[], size_t) { return refuse(c, "fmi2GetDerivatives"); }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real[], size_t) { return refuse(c, "fmi2GetEventIndicators"); }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real[], size_t) { return refuse(c, "fmi2GetContinuousStates"); }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real[], size_t) {
  return refuse(c, "fmi2GetNominalsOfContinuousStates");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                       const fmi2Real[]) {
  return refuse(c, "fmi2SetRealInputDerivatives (canInterpolateInputs is false: W_D_dot is the input's slope)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                        fmi2Real[]) {
  return refuse(c, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean) {
  Instance* inst = as_instance(c);
  if (!inst) return fmi2Error;
  return status_of(guarded(inst, "fmi2DoStep", [&] {
    const auto report = inst->slave->do_step(currentCommunicationPoint, communicationStepSize);
    if (report.cavitation) {
      inst->warning(fmt::format("the main pressure fell below hydraulics.vapour_pressure at t = {:.9g} s: the oil "
                                "would cavitate and the model does not hold there",
                                report.cavitation_time_s));
      return Severity::warning;
    }
    return Severity::ok;
  }));
}

fmi2Status fmi2CancelStep(fmi2Component c) { return refuse(c, "fmi2CancelStep (doStep never returns pending)"); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) {
  return refuse(c, "fmi2GetStatus (doStep never returns pending)");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value) {
  return call(c, "fmi2GetRealStatus", [&](Instance& inst) {
    if (s != fmi2LastSuccessfulTime || !value) throw InputError("only fmi2LastSuccessfulTime is a real status");
    *value = inst.slave->time();
  });
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) {
  return refuse(c, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* value) {
  return call(c, "fmi2GetBooleanStatus", [&](Instance&) {
    if (s != fmi2Terminated || !value) throw InputError("only fmi2Terminated is a boolean status");
    *value = fmi2False;
  });
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) {
  return refuse(c, "fmi2GetStringStatus");
}

}  // extern "C"
