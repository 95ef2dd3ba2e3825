// The FMI 3.0 co-simulation functions of the isusim FMU (declared in
// include/isusim/fmu/fmi_functions.h; behaviour in docs/fmu.md).
#include <fmt/format.h>

#include "instance.h"
#include "isusim/fmu/fmi_functions.h"

using isusim::InputError;
using isusim::fmu::Instance;
using isusim::fmu::Severity;
using isusim::fmu::Slave;
using isusim::fmu::guarded;

namespace {

struct Env {
  fmi3InstanceEnvironment environment = nullptr;
  fmi3LogMessageCallback callback = nullptr;
};

Instance* as_instance(fmi3Instance i) { return static_cast<Instance*>(i); }

fmi3Status status_of(Severity s) { return static_cast<fmi3Status>(static_cast<int>(s)); }

// Guards f, whose success is fmi3OK, on an instance that must exist.
template <class F>
fmi3Status call(fmi3Instance instance, const char* function, F&& f) {
  Instance* inst = as_instance(instance);
  if (!inst) return fmi3Error;
  return status_of(guarded(inst, function, [&] {
    f(*inst);
    return Severity::ok;
  }));
}

// A function of an interface type this FMU does not implement.
fmi3Status refuse(fmi3Instance instance, const char* function) {
  if (Instance* inst = as_instance(instance)) {
    inst->error(fmt::format("{}: not available in this co-simulation FMU", function));
  }
  return fmi3Error;
}

// Variables of a type the FMU has none of: only an empty request succeeds.
fmi3Status no_variables(fmi3Instance instance, const char* function, size_t n, const char* type) {
  if (n == 0) return fmi3OK;
  if (Instance* inst = as_instance(instance)) inst->error(fmt::format("{}: the FMU has no {} variables", function, type));
  return fmi3Error;
}

void check_counts(size_t nValueReferences, size_t nValues) {
  if (nValueReferences != nValues) {
    throw InputError(fmt::format("{} value references but {} values (every variable is a scalar)", nValueReferences,
                                 nValues));
  }
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return "3.0"; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t, const fmi3String[]) {
  return call(instance, "fmi3SetDebugLogging", [&](Instance& inst) { inst.logging_on = loggingOn; });
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                          fmi3InstanceEnvironment environment, fmi3LogMessageCallback logMessage) {
  if (logMessage) logMessage(environment, fmi3Error, "logStatusError", "isusim is a co-simulation FMU (no Model Exchange)");
  return nullptr;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean, const fmi3ValueReference[], size_t,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback) {
  Instance* inst = nullptr;
  try {
    inst = new Instance;
    inst->name = instanceName ? instanceName : "isusim";
    inst->logging_on = loggingOn;
    if (logMessage) {
      inst->log = [instanceEnvironment, logMessage](Severity s, const char* category, const std::string& message) {
        logMessage(instanceEnvironment, status_of(s), category, message.c_str());
      };
    }
  } catch (...) {
    delete inst;
    return nullptr;
  }
  const Severity s = guarded(inst, "fmi3InstantiateCoSimulation", [&] {
    if (eventModeUsed) throw InputError("event mode is not supported (the FMU has no clocks or events for the master)");
    if (!resourcePath) throw InputError("no resourcePath: the FMU reads its configuration from resources/");
    inst->slave = isusim::fmu::make_slave(resourcePath, false, instantiationToken);
    return Severity::ok;
  });
  if (s != Severity::ok) {
    delete inst;
    return nullptr;
  }
  return inst;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                               fmi3InstanceEnvironment environment, fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
  if (logMessage) logMessage(environment, fmi3Error, "logStatusError", "isusim is a co-simulation FMU (no Scheduled Execution)");
  return nullptr;
}

void fmi3FreeInstance(fmi3Instance instance) { delete as_instance(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean, fmi3Float64, fmi3Float64 startTime,
                                       fmi3Boolean, fmi3Float64) {
  return call(instance, "fmi3EnterInitializationMode",
              [&](Instance& inst) { inst.slave->enter_initialization(startTime); });
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
  return call(instance, "fmi3ExitInitializationMode", [&](Instance& inst) { inst.slave->exit_initialization(); });
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { return refuse(instance, "fmi3EnterEventMode"); }

fmi3Status fmi3Terminate(fmi3Instance instance) {
  return call(instance, "fmi3Terminate", [&](Instance& inst) { inst.slave->terminate(); });
}

fmi3Status fmi3Reset(fmi3Instance instance) {
  return call(instance, "fmi3Reset", [&](Instance& inst) { inst.slave->reset(); });
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues) {
  return call(instance, "fmi3GetFloat64", [&](Instance& inst) {
    check_counts(nvr, nValues);
    for (size_t i = 0; i < nvr; ++i) values[i] = inst.slave->get_float64(vr[i]);
  });
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 values[],
                          size_t nValues) {
  return call(instance, "fmi3SetFloat64", [&](Instance& inst) {
    check_counts(nvr, nValues);
    for (size_t i = 0; i < nvr; ++i) inst.slave->set_float64(vr[i], values[i]);
  });
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues) {
  return call(instance, "fmi3GetInt32", [&](Instance& inst) {
    check_counts(nvr, nValues);
    for (size_t i = 0; i < nvr; ++i) values[i] = inst.slave->get_int32(vr[i]);
  });
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues) {
  return call(instance, "fmi3SetInt32", [&](Instance& inst) {
    check_counts(nvr, nValues);
    for (size_t i = 0; i < nvr; ++i) inst.slave->set_int32(vr[i], values[i]);
  });
}

#define ISUSIM_NO_VARIABLES(Name, Type, Label)                                                                  \
  fmi3Status fmi3Get##Name(fmi3Instance instance, const fmi3ValueReference[], size_t nvr, Type[], size_t) {     \
    return no_variables(instance, "fmi3Get" #Name, nvr, Label);                                                \
  }                                                                                                            \
  fmi3Status fmi3Set##Name(fmi3Instance instance, const fmi3ValueReference[], size_t nvr, const Type[], size_t) { \
    return no_variables(instance, "fmi3Set" #Name, nvr, Label);                                                \
  }
ISUSIM_NO_VARIABLES(Float32, fmi3Float32, "Float32")
ISUSIM_NO_VARIABLES(Int8, fmi3Int8, "Int8")
ISUSIM_NO_VARIABLES(UInt8, fmi3UInt8, "UInt8")
ISUSIM_NO_VARIABLES(Int16, fmi3Int16, "Int16")
ISUSIM_NO_VARIABLES(UInt16, fmi3UInt16, "UInt16")
ISUSIM_NO_VARIABLES(UInt32, fmi3UInt32, "UInt32")
ISUSIM_NO_VARIABLES(Int64, fmi3Int64, "Int64")
ISUSIM_NO_VARIABLES(UInt64, fmi3UInt64, "UInt64")
ISUSIM_NO_VARIABLES(Boolean, fmi3Boolean, "Boolean")
ISUSIM_NO_VARIABLES(String, fmi3String, "String")
#undef ISUSIM_NO_VARIABLES

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference[], size_t nvr, size_t[], fmi3Binary[], size_t) {
  return no_variables(instance, "fmi3GetBinary", nvr, "Binary");
}
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference[], size_t nvr, const size_t[],
                         const fmi3Binary[], size_t) {
  return no_variables(instance, "fmi3SetBinary", nvr, "Binary");
}
fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference[], size_t nvr, fmi3Clock[]) {
  return no_variables(instance, "fmi3GetClock", nvr, "Clock");
}
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference[], size_t nvr, const fmi3Clock[]) {
  return no_variables(instance, "fmi3SetClock", nvr, "Clock");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference, size_t*) {
  return refuse(instance, "fmi3GetNumberOfVariableDependencies (the model description lists no dependencies)");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference, size_t[], fmi3ValueReference[],
                                       size_t[], fmi3DependencyKind[], size_t) {
  return refuse(instance, "fmi3GetVariableDependencies (the model description lists no dependencies)");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState* FMUState) {
  return call(instance, "fmi3GetFMUState", [&](Instance& inst) { isusim::fmu::save_state(*inst.slave, FMUState); });
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
  return call(instance, "fmi3SetFMUState", [&](Instance& inst) { isusim::fmu::restore_state(*inst.slave, FMUState); });
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState* FMUState) {
  return call(instance, "fmi3FreeFMUState", [&](Instance&) { isusim::fmu::free_state(FMUState); });
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t* size) {
  return call(instance, "fmi3SerializedFMUStateSize",
              [&](Instance&) { isusim::fmu::serialized_state_size(FMUState, size); });
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size) {
  return call(instance, "fmi3SerializeFMUState",
              [&](Instance&) { isusim::fmu::serialize_state(FMUState, serializedState, size); });
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState* FMUState) {
  return call(instance, "fmi3DeserializeFMUState",
              [&](Instance&) { isusim::fmu::deserialize_state(serializedState, size, FMUState); });
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference[], size_t,
                                        const fmi3ValueReference[], size_t, const fmi3Float64[], size_t, fmi3Float64[],
                                        size_t) {
  return refuse(instance, "fmi3GetDirectionalDerivative");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference[], size_t,
                                    const fmi3ValueReference[], size_t, const fmi3Float64[], size_t, fmi3Float64[],
                                    size_t) {
  return refuse(instance, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
  return refuse(instance, "fmi3EnterConfigurationMode (no structural parameters)");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
  return refuse(instance, "fmi3ExitConfigurationMode (no structural parameters)");
}
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3Float64[],
                                  fmi3IntervalQualifier[]) {
  return refuse(instance, "fmi3GetIntervalDecimal (no clocks)");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3UInt64[],
                                   fmi3UInt64[], fmi3IntervalQualifier[]) {
  return refuse(instance, "fmi3GetIntervalFraction (no clocks)");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3Float64[]) {
  return refuse(instance, "fmi3GetShiftDecimal (no clocks)");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[]) {
  return refuse(instance, "fmi3GetShiftFraction (no clocks)");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3Float64[]) {
  return refuse(instance, "fmi3SetIntervalDecimal (no clocks)");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3UInt64[],
                                   const fmi3UInt64[]) {
  return refuse(instance, "fmi3SetIntervalFraction (no clocks)");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3Float64[]) {
  return refuse(instance, "fmi3SetShiftDecimal (no clocks)");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3UInt64[],
                                const fmi3UInt64[]) {
  return refuse(instance, "fmi3SetShiftFraction (no clocks)");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
  return refuse(instance, "fmi3EvaluateDiscreteStates (no event mode)");
}
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*,
                                    fmi3Boolean*, fmi3Float64*) {
  return refuse(instance, "fmi3UpdateDiscreteStates (no event mode)");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { return refuse(instance, "fmi3EnterContinuousTimeMode"); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean, fmi3Boolean*, fmi3Boolean*) {
  return refuse(instance, "fmi3CompletedIntegratorStep");
}
fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64) { return refuse(instance, "fmi3SetTime"); }
fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64[], size_t) {
  return refuse(instance, "fmi3SetContinuousStates");
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64[], size_t) {
  return refuse(instance, "fmi3GetContinuousStateDerivatives");
}
fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64[], size_t) {
  return refuse(instance, "fmi3GetEventIndicators");
}
fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64[], size_t) {
  return refuse(instance, "fmi3GetContinuousStates");
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64[], size_t) {
  return refuse(instance, "fmi3GetNominalsOfContinuousStates");
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t*) {
  return refuse(instance, "fmi3GetNumberOfEventIndicators");
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t*) {
  return refuse(instance, "fmi3GetNumberOfContinuousStates");
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
  return call(instance, "fmi3EnterStepMode", [&](Instance& inst) {
    if (inst.slave->phase() != isusim::fmu::Phase::step) throw InputError("the instance is not initialised");
  });
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3Int32[],
                                    fmi3Float64[], size_t) {
  return refuse(instance, "fmi3GetOutputDerivatives (maxOutputDerivativeOrder is 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean, fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation,
                      fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
  Instance* inst = as_instance(instance);
  if (!inst) return fmi3Error;
  if (eventHandlingNeeded) *eventHandlingNeeded = false;
  if (terminateSimulation) *terminateSimulation = false;
  if (earlyReturn) *earlyReturn = false;
  const Severity s = guarded(inst, "fmi3DoStep", [&] {
    const auto report = inst->slave->do_step(currentCommunicationPoint, communicationStepSize);
    if (report.cavitation) {
      inst->warning(fmt::format("the main pressure fell below hydraulics.vapour_pressure at t = {:.9g} s: the oil "
                                "would cavitate and the model does not hold there",
                                report.cavitation_time_s));
      return Severity::warning;
    }
    return Severity::ok;
  });
  if (lastSuccessfulTime) *lastSuccessfulTime = inst->slave->time();
  return status_of(s);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference, fmi3Float64) {
  return refuse(instance, "fmi3ActivateModelPartition");
}

}  // extern "C"
