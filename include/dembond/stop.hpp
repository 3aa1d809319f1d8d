// The one stop flag of a process: Ctrl-C, SIGTERM and SIGHUP set it, and every loop that can
// run long (a stage's steps, a packing's set-up, a sweep, a farm, a calibration) reads it and
// ends cleanly, its outputs complete. It sits at the bottom of the house so that the sample
// generators can see it as well as the run layer.
#pragma once

namespace dembond {

/// Ask every running scenario to stop at the end of its current step.
void request_stop();
bool stop_requested();
/// Withdraws a stop request (a Python session goes on after KeyboardInterrupt).
void clear_stop_request();
/// SIGINT, SIGTERM and SIGHUP request a stop; a second SIGINT ends the process (exit 130).
void install_interrupt_handler();

}  // namespace dembond
