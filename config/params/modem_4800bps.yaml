# Acoustic modem preset: a mid-range, high-rate class (docs/COMMS.md, "Modem presets", which
# says which figures are datasheet numbers and which are estimates). Include it in a scenario to
# give the team an acoustic channel (uvms_acomms); controller.communication picks the use.
comms:
  modem:
    name: 4800bps
    source: "class of the Teledyne Benthos ATM-900 series / EvoLogics S2C R 18/34 (data rates of a few kbit/s, km ranges); the rate and frame size are this class's round figures, the overheads estimates"
    bit_rate_bps: 4800.0        # payload bit rate
    max_payload_bytes: 1000     # largest frame the modem takes
    header_bytes: 8             # addressing, CRC (estimate)
    overhead_s: 0.08            # preamble, synchronisation, guard (estimate)
    max_range_m: 3500.0         # stated range class
    range_loss_width_m: 350.0   # logistic width: loss 1/2 at max range (model choice)
  loss_rate: 0.0
controller:
  explicit:
    period_s: 0.2               # one 32-byte frame takes 0.15 s here: every other tick
    max_age_s: 2.0
