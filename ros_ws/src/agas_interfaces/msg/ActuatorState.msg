# State of the four pneumatic muscle actuators (risers A, B, C, D) and of the gas budget.

uint8 STATUS_OK = 0
uint8 STATUS_REFUSED_NO_GAS = 1   # a vent was refused: the gas left could not re-pressurise that riser
uint8 STATUS_REFUSED_INVALID = 2  # the command was malformed and ignored (see message)
uint8 STATUS_WATCHDOG = 3         # no command within its timeout: every riser re-pressurised

std_msgs/Header header
uint32 command_count                   # commands processed so far (0: command_stamp not set yet)
builtin_interfaces/Time command_stamp  # header.stamp of the last command processed
builtin_interfaces/Time watchdog_deadline  # sim time at which the watchdog re-pressurises (zero: none)
bool[4] vented                         # valve state per riser: true = vented
float64[4] contraction                 # riser shortening at header.stamp, 1 = pressurised, 0 = vented
uint32 inputs_used                     # vent inputs accepted so far
int32 inputs_remaining                 # vent inputs the gas left can still undo; -1 = budget not enforced
uint8 status                           # outcome of the last command, STATUS_*
string message                         # human-readable reason when status != STATUS_OK
# The actuator model, so that a subscriber (the dynamics node) extrapolates the contraction
# with the constants the publisher uses: pma_node's parameters are their one source.
float64 vent_time_constant_s           # riser contraction time constant when venting, s
float64 pressurise_time_constant_s     # riser contraction time constant when re-pressurising, s
