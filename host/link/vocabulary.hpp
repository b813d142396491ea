#pragma once
// The names of the host-link vocabulary (hal/api/devices/host_messages.hpp, fault_code.hpp) as users see
// them in command output and JSON: lower case, hyphenated, one name per enumerator. A value outside its
// enum (a newer firmware) is "unknown". Pure functions returning string literals; thread-safe.

#include <cstdint>

#include "hal/api/devices/fault_code.hpp"
#include "hal/api/devices/host_messages.hpp"

namespace gk::host::link {

const char* to_string(hal::GraspType t);
const char* to_string(hal::SequencerPhase p);
const char* to_string(hal::GraspOutcome o);
const char* to_string(hal::GraspReason r);
const char* to_string(hal::FaultCode c);
const char* to_string(hal::DeviceId d);
const char* to_string(hal::ExplorePhase p);
const char* to_string(hal::ExploreOutcome o);
const char* to_string(hal::ExploreReason r);

// The name of a packed fault code's FaultCode (FaultReport::code, StatusReport::first_fault_code).
const char* fault_name(std::uint16_t code);

// True for outcomes that end a grasp (everything but kNone, kBlocked and kReached).
bool is_final(hal::GraspOutcome o);

}  // namespace gk::host::link
