#pragma once
/// The defaults of the lockstep protocol's timeouts, in one place (docs/ICD.md, "Lockstep
/// protocol"): the plant's config (plant_config.h), the protocol (lockstep.h) and the
/// controllers' config (controller_config.h) all start from these. A scenario sets them under
/// `sim.lockstep` (config/params/sim_defaults.yaml). All are wall-clock seconds. This header
/// needs no LCM, so the plant's and the controllers' Eigen-only libraries may include it.

namespace uvms::bus {

/// A tick unanswered for this long is re-published (sensors included) [s].
inline constexpr double kDefaultRetransmitTimeoutS = 0.05;
/// A controller silent for this long is declared lost [s].
inline constexpr double kDefaultLostLimitS = 5.0;
/// The plant waits this long for every controller's hello before it gives up [s].
inline constexpr double kDefaultHelloTimeoutS = 30.0;
/// A controller that hears no SIM_TICK for this long (after the first) exits 4 [s].
inline constexpr double kDefaultTickTimeoutS = 5.0;

}  // namespace uvms::bus
