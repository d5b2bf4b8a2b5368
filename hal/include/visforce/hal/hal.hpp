#pragma once
// The HAL bundle: every door to the world the partitions use, handed over once at start-up as
// plain references (ArduPilot's AP_HAL pattern). Each backend owns statically allocated
// implementations and fills one Hal: the board (hal/board/<name>/), the emulator (host_emu/),
// and tests (test doubles).
//
// Periodic activation is not in the bundle: it belongs to whoever runs the partitions (the
// board's run loop, the emulator's scheduler), not to the partitions themselves.

#include "visforce/hal/analog_out.hpp"
#include "visforce/hal/can_port.hpp"
#include "visforce/hal/clock.hpp"
#include "visforce/hal/digital_io.hpp"
#include "visforce/hal/encoder_in.hpp"
#include "visforce/hal/frame_grabber.hpp"
#include "visforce/hal/stage_clock.hpp"
#include "visforce/hal/watchdog.hpp"

namespace visforce::hal {

struct Hal {
  Clock& clock;                 ///< monotonic µs
  CanPort& can;                 ///< the bus of the SCHUNK force/torque sensor
  AnalogOut& analog_out;        ///< six drive velocity references (±10 V)
  EncoderIn& encoders;          ///< six absolute joint encoders
  DigitalIo& digital_io;        ///< drive enables, brakes, emergency stop
  FrameGrabber& frame_grabber;  ///< camera images (vision partition)
  Watchdog& watchdog;           ///< kicked by the control partition every cycle
  /// Time stamps of the partitions' stage monitors; null: measured with `clock`.
  StageClock* stage_clock = nullptr;
};

}  // namespace visforce::hal
