// SIGINT and SIGTERM (Ctrl-C, a scheduler's scancel) to the engine: noted, not fatal, so that the loop can ask the
// fluid to write its fields and stop, and end with a final checkpoint the run can be restarted from.
#pragma once

namespace tfsi::engine {

// Installs the handlers (once; the previous disposition is replaced).
void install_interrupt_handlers();
// The signal received since, or 0.
int interrupt_signal();
const char* signal_name(int sig);

}  // namespace tfsi::engine
